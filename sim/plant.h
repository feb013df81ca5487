// Software-in-the-loop plant: a planar serial arm of rigid links with an elastic joint at every
// joint, the spring between the primary actuator (equilibrium angle phi_p) and the link, its
// compliance set by the VSA position phi_c through the arm's VSA profile (2.26)-(2.28):
//   tau_i = (phi_p,i - q_i) / q_c(phi_c,i) - b q_dot_i.
// Units are the thesis's normalized ones (lengths by the reach L, weights by the arm weight f_g,
// time in seconds with unit gravitational acceleration). Link i has mass m_i = w_i (its
// normalized weight, or `link_mass` when given) at its mass centre and inertia m_i l_i^2 / 12
// about it.
//
// Rigid-body dynamics in absolute link angles theta (theta_j = q_1 + ... + q_j) have the closed
// form of a planar chain:
//   sum_k D_jk cos(theta_j - theta_k) theta_ddot_k + I_j theta_ddot_j
//       + sum_k D_jk sin(theta_j - theta_k) theta_dot_k^2 = Q_theta,j,
//   D_jk = sum_i m_i a_ij a_ik,  a_ij = l_j (j < i), c_i l_i (j = i), 0 (j > i),
// with Q_theta = A^-T Q_q for the joint-space force Q_q = tau - g(q) + J^T F_ext (g: the core's
// gravity torque, the torque the springs must supply to hold the links). Actuators follow their
// commands as first-order lags limited in velocity.
#pragma once

#include <functional>

#include <Eigen/Dense>

#include "pcc_arm.h"

namespace pcc {

struct PlantParams {
  double joint_damping = 0.05;          // b, normalized torque per rad/s
  double actuator_time_constant = 0.005;  // s, first-order lag of every actuator
  double primary_velocity_max = 10.0;   // rad/s
  double vsa_velocity_max = 10.0;       // rad/s
  Eigen::VectorXd link_mass;            // empty: the arm's link weights
  Eigen::VectorXd link_inertia;         // about the mass centres; empty: m l^2 / 12
};

// An end-effector force F_W(p, v) of the environment, evaluated at every RK4 stage.
using EndEffectorForce = std::function<Eigen::Vector2d(const Eigen::Vector2d& p, const Eigen::Vector2d& v)>;

struct PlantState {
  Eigen::VectorXd q, q_dot;    // link angles relative to the previous link (rad, rad/s)
  Eigen::VectorXd phi_p, phi_c;  // actuator positions (rad)
};

class Plant {
 public:
  // Throws std::invalid_argument on a non-positive mass or inertia.
  Plant(const pcc_arm_t& arm, PlantParams params);
  int n() const { return n_; }
  const pcc_arm_t& arm() const { return arm_; }

  // A state at rest at q with the actuators at phi.
  PlantState AtRest(const Eigen::VectorXd& q, const Eigen::VectorXd& phi) const;
  // Joint accelerations for the state and an end-effector force F_W (base frame).
  Eigen::VectorXd Acceleration(const PlantState& s, const Eigen::Vector2d& F_W) const;
  // One RK4 step of dt seconds towards the actuator commands (phi_cmd = [phi_p; phi_c]).
  void Step(PlantState* s, const Eigen::VectorXd& phi_cmd, const Eigen::Vector2d& F_W, double dt) const;
  // Same with a force that depends on the end-effector position and velocity.
  void StepWithForce(PlantState* s, const Eigen::VectorXd& phi_cmd, const EndEffectorForce& F, double dt) const;

  // Kinetic + gravitational + spring energy (no damping: conserved with the actuators held).
  double Energy(const PlantState& s) const;
  // Static equilibrium of the links for actuators phi, end-effector force F_W and a constant joint
  // torque tau_0 added to the springs' (empty: none), by Newton from q_guess. False if it does not
  // converge.
  bool Equilibrium(const Eigen::VectorXd& phi, const Eigen::Vector2d& F_W, const Eigen::VectorXd& q_guess,
                   Eigen::VectorXd* q, const Eigen::VectorXd& tau_0 = Eigen::VectorXd()) const;
  // The joint torque that makes q a static equilibrium for actuators phi: it balances the springs
  // and gravity there, tau_0 = g(q) - (phi_p - q) / q_c.
  Eigen::VectorXd Preload(const Eigen::VectorXd& q, const Eigen::VectorXd& phi) const;
  // The compliance probe about the configuration q: the links held at q by the constant preload
  // (whatever else holds them there, e.g. the inertial torques of a moving arm), then small static
  // loads in 8 directions; the end-effector displacements from f(q) are fitted to C_x (2 x 2, least
  // squares). dx_x (optional): the displacement under the load along +x. At an equilibrium the
  // preload is zero and this is the equilibrium's compliance.
  bool ProbeCompliance(const Eigen::VectorXd& phi, const Eigen::VectorXd& q, double load, Eigen::Matrix2d* C_x,
                       Eigen::Vector2d* dx_x = nullptr) const;
  Eigen::Vector2d EndEffector(const Eigen::VectorXd& q) const;
  Eigen::Vector2d EndEffectorVelocity(const Eigen::VectorXd& q, const Eigen::VectorXd& q_dot) const;
  // Joint spring torques (phi_p - q) / q_c(phi_c), without the damping.
  Eigen::VectorXd SpringTorque(const Eigen::VectorXd& q, const Eigen::VectorXd& phi) const;

 private:
  Eigen::VectorXd Gravity(const Eigen::VectorXd& q) const;
  Eigen::MatrixXd Jacobian(const Eigen::VectorXd& q) const;
  pcc_arm_t arm_;
  PlantParams p_;
  int n_;
  Eigen::VectorXd m_, I_;
  Eigen::MatrixXd a_, D_;
};

}  // namespace pcc
