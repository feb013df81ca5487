#include "plant.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "pcc_actuator.h"
#include "pcc_kinematics.h"

namespace pcc {

using Eigen::MatrixXd;
using Eigen::VectorXd;

Plant::Plant(const pcc_arm_t& arm, PlantParams params) : arm_(arm), p_(std::move(params)), n_(arm.n_joints) {
  m_.resize(n_);
  I_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    m_(i) = p_.link_mass.size() == n_ ? p_.link_mass(i) : arm.link_weight[i];
    I_(i) = p_.link_inertia.size() == n_ ? p_.link_inertia(i) : m_(i) * arm.link_length[i] * arm.link_length[i] / 12.0;
    if (!(m_(i) > 0.0)) {
      throw std::invalid_argument("plant: link " + std::to_string(i + 1) + " needs a positive mass, got " +
                                  std::to_string(m_(i)));
    }
  }
  a_ = MatrixXd::Zero(n_, n_);  // a_(i, j): lever of angle j on the mass centre of link i
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j <= i; ++j) a_(i, j) = j < i ? arm.link_length[j] : arm.com_fraction[i] * arm.link_length[i];
  D_ = a_.transpose() * m_.asDiagonal() * a_;
}

PlantState Plant::AtRest(const VectorXd& q, const VectorXd& phi) const {
  return {q, VectorXd::Zero(n_), phi.head(n_), phi.tail(n_)};
}

VectorXd Plant::SpringTorque(const VectorXd& q, const VectorXd& phi) const {
  VectorXd tau(n_);
  for (int i = 0; i < n_; ++i) tau(i) = (phi(i) - q(i)) / pcc_vsa_qc(&arm_.vsa[i], phi(n_ + i));
  return tau;
}

VectorXd Plant::Gravity(const VectorXd& q) const {
  pcc_kin_t kin;
  pcc_fk(&arm_, q.data(), &kin);
  VectorXd g(n_);
  pcc_gravity_torque(&arm_, &kin, g.data());
  return g;
}

MatrixXd Plant::Jacobian(const VectorXd& q) const {
  pcc_kin_t kin;
  pcc_fk(&arm_, q.data(), &kin);
  pcc_mat_t J;
  pcc_jacobian_pp(&kin, 2, &J);
  MatrixXd out(2, n_);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < n_; ++c) out(r, c) = J.a[r][c];
  return out;
}

Eigen::Vector2d Plant::EndEffector(const VectorXd& q) const {
  pcc_kin_t kin;
  pcc_fk(&arm_, q.data(), &kin);
  return {kin.p_W[n_][0], kin.p_W[n_][1]};
}

VectorXd Plant::Acceleration(const PlantState& s, const Eigen::Vector2d& F_W) const {
  VectorXd phi(2 * n_);
  phi << s.phi_p, s.phi_c;
  const VectorXd Qq = SpringTorque(s.q, phi) - p_.joint_damping * s.q_dot - Gravity(s.q) + Jacobian(s.q).transpose() * F_W;
  VectorXd th(n_), thd(n_), Qth(n_);
  double a = 0.0, ad = 0.0;
  for (int j = 0; j < n_; ++j) th(j) = (a += s.q(j)), thd(j) = (ad += s.q_dot(j));
  for (int j = 0; j < n_; ++j) Qth(j) = Qq(j) - (j + 1 < n_ ? Qq(j + 1) : 0.0);  // A^-T Q_q
  MatrixXd M(n_, n_);
  VectorXd rhs = Qth;
  for (int j = 0; j < n_; ++j)
    for (int k = 0; k < n_; ++k) {
      M(j, k) = D_(j, k) * std::cos(th(j) - th(k)) + (j == k ? I_(j) : 0.0);
      rhs(j) -= D_(j, k) * std::sin(th(j) - th(k)) * thd(k) * thd(k);
    }
  const VectorXd thdd = M.llt().solve(rhs);
  VectorXd qdd(n_);
  for (int j = 0; j < n_; ++j) qdd(j) = thdd(j) - (j > 0 ? thdd(j - 1) : 0.0);
  return qdd;
}

Eigen::Vector2d Plant::EndEffectorVelocity(const VectorXd& q, const VectorXd& q_dot) const {
  return Jacobian(q) * q_dot;
}

void Plant::Step(PlantState* s, const VectorXd& phi_cmd, const Eigen::Vector2d& F_W, double dt) const {
  StepWithForce(s, phi_cmd, [&F_W](const Eigen::Vector2d&, const Eigen::Vector2d&) { return F_W; }, dt);
}

void Plant::StepWithForce(PlantState* s, const VectorXd& phi_cmd, const EndEffectorForce& F, double dt) const {
  // state derivative: (q_dot, q_ddot, phi_dot) with the rate-limited first-order actuators
  auto deriv = [&](const PlantState& x, PlantState* d) {
    d->q = x.q_dot;
    d->q_dot = Acceleration(x, F(EndEffector(x.q), EndEffectorVelocity(x.q, x.q_dot)));
    d->phi_p.resize(n_);
    d->phi_c.resize(n_);
    for (int i = 0; i < n_; ++i) {
      d->phi_p(i) = std::clamp((phi_cmd(i) - x.phi_p(i)) / p_.actuator_time_constant, -p_.primary_velocity_max,
                               p_.primary_velocity_max);
      d->phi_c(i) = std::clamp((phi_cmd(n_ + i) - x.phi_c(i)) / p_.actuator_time_constant, -p_.vsa_velocity_max,
                               p_.vsa_velocity_max);
    }
  };
  auto add = [](const PlantState& x, const PlantState& d, double h) {
    return PlantState{x.q + h * d.q, x.q_dot + h * d.q_dot, x.phi_p + h * d.phi_p, x.phi_c + h * d.phi_c};
  };
  PlantState k1, k2, k3, k4;
  deriv(*s, &k1);
  deriv(add(*s, k1, 0.5 * dt), &k2);
  deriv(add(*s, k2, 0.5 * dt), &k3);
  deriv(add(*s, k3, dt), &k4);
  s->q += dt / 6.0 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
  s->q_dot += dt / 6.0 * (k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot);
  s->phi_p += dt / 6.0 * (k1.phi_p + 2.0 * k2.phi_p + 2.0 * k3.phi_p + k4.phi_p);
  s->phi_c += dt / 6.0 * (k1.phi_c + 2.0 * k2.phi_c + 2.0 * k3.phi_c + k4.phi_c);
}

double Plant::Energy(const PlantState& s) const {
  VectorXd thd(n_);
  double ad = 0.0;
  for (int j = 0; j < n_; ++j) thd(j) = (ad += s.q_dot(j));
  VectorXd th(n_);
  double a = 0.0;
  for (int j = 0; j < n_; ++j) th(j) = (a += s.q(j));
  double T = 0.0;
  for (int j = 0; j < n_; ++j) {
    T += 0.5 * I_(j) * thd(j) * thd(j);
    for (int k = 0; k < n_; ++k) T += 0.5 * D_(j, k) * std::cos(th(j) - th(k)) * thd(j) * thd(k);
  }
  // gravity: V = -sum_i w_i c_i . d (its gradient is the core's g(q))
  double V = 0.0;
  if (arm_.gravity_on) {
    for (int i = 0; i < n_; ++i) {
      double cx = 0.0, cy = 0.0;
      for (int j = 0; j <= i; ++j) cx += a_(i, j) * std::cos(th(j)), cy += a_(i, j) * std::sin(th(j));
      V -= arm_.link_weight[i] * (cx * arm_.gravity_dir_W[0] + cy * arm_.gravity_dir_W[1]);
    }
  }
  for (int i = 0; i < n_; ++i) {
    const double d = s.phi_p(i) - s.q(i);
    V += 0.5 * d * d / pcc_vsa_qc(&arm_.vsa[i], s.phi_c(i));
  }
  return T + V;
}

bool Plant::Equilibrium(const VectorXd& phi, const Eigen::Vector2d& F_W, const VectorXd& q_guess, VectorXd* q,
                        const VectorXd& tau_0) const {
  const VectorXd preload = tau_0.size() == n_ ? tau_0 : VectorXd::Zero(n_);
  auto residual = [&](const VectorXd& x) {
    return VectorXd(SpringTorque(x, phi) + preload - Gravity(x) + Jacobian(x).transpose() * F_W);
  };
  *q = q_guess;
  for (int it = 0; it < 50; ++it) {
    const VectorXd r = residual(*q);
    if (r.norm() < 1e-13) return true;
    MatrixXd dR(n_, n_);
    const double h = 1e-6;
    for (int k = 0; k < n_; ++k) {
      VectorXd qp = *q, qm = *q;
      qp(k) += h;
      qm(k) -= h;
      dR.col(k) = (residual(qp) - residual(qm)) / (2.0 * h);
    }
    *q -= dR.partialPivLu().solve(r);
    if (!q->allFinite()) return false;
  }
  return residual(*q).norm() < 1e-11;
}

VectorXd Plant::Preload(const VectorXd& q, const VectorXd& phi) const { return Gravity(q) - SpringTorque(q, phi); }

bool Plant::ProbeCompliance(const VectorXd& phi, const VectorXd& q, double load, Eigen::Matrix2d* C_x,
                            Eigen::Vector2d* dx_x) const {
  // Holding q by a constant torque keeps the stiffness the springs and gravity have at q: in a
  // moving arm the equilibrium of the actuators alone lies elsewhere (displaced by q_c times the
  // inertial torques) and its compliance is not the one the end effector has now.
  const VectorXd tau_0 = Preload(q, phi);
  const Eigen::Vector2d x0 = EndEffector(q);
  // loads in 8 directions; opposite pairs cancel the second-order term of the displacement
  const int k = 8;
  Eigen::MatrixXd F(2, k), X(2, k);
  for (int i = 0; i < k; ++i) {
    const double a = 2.0 * M_PI * i / k;
    F.col(i) = load * Eigen::Vector2d(std::cos(a), std::sin(a));
    VectorXd qi;
    if (!Equilibrium(phi, F.col(i), q, &qi, tau_0)) return false;
    X.col(i) = EndEffector(qi) - x0;
  }
  *C_x = X * F.transpose() * (F * F.transpose()).inverse();
  if (dx_x != nullptr) *dx_x = X.col(0);
  return C_x->allFinite();
}

}  // namespace pcc
