#include "local/velocity_solver.h"

#include <cmath>
#include <cstdlib>

namespace pcc {

VelocitySolver::VelocitySolver(const Model& model, Criterion criterion, VectorXd diagonal_weights)
    : model_(model), criterion_(criterion), diag_(std::move(diagonal_weights)) {
  if (criterion == Criterion::kDiagonal && diag_.size() != model.n()) std::abort();
}

bool VelocitySolver::Weight(const VectorXd& q, MatrixXd* W) const {
  switch (criterion_) {
    case Criterion::kActuator: {
      if (model_.kinematic_only()) {
        *W = model_.transmission().array().square().matrix().asDiagonal();
        return true;
      }
      pcc_mat_t Wc;
      if (pcc_actuator_weight(&model_.arm(), q.data(), &Wc) != PCC_OK) return false;
      *W = FromCore(Wc);
      return true;
    }
    case Criterion::kJoint:
      *W = MatrixXd::Identity(model_.n(), model_.n());
      return true;
    case Criterion::kDiagonal:
      *W = diag_.asDiagonal();
      return true;
  }
  return false;
}

int VelocitySolver::Sns(const VectorXd& q, const VectorXd& x_dot, const VectorXd* qd_pref, const double* lo,
                        const double* hi, int task_scaling, VectorXd* qd, pcc_sns_result_t* result) {
  ToCore(model_.Jacobian(q), &ws_.J);
  MatrixXd W;
  if (!Weight(q, &W)) return PCC_ERR_DOMAIN;
  ToCore(W, &ws_.W);
  qd->resize(model_.n());
  const pcc_sns_problem_t p{&ws_.J, &ws_.W, x_dot.data(), qd_pref ? qd_pref->data() : nullptr, lo, hi, 0.0,
                            nullptr, task_scaling, nullptr, 0};
  return pcc_sns_solve(&p, qd->data(), result, &ws_.sns);
}

int VelocitySolver::Solve(const VectorXd& q, const VectorXd& x_dot, double dt, const VectorXd* qd_pref,
                          VectorXd* qd, pcc_sns_result_t* result, unsigned hold) {
  double lo[PCC_MAX_Q], hi[PCC_MAX_Q];
  for (int i = 0; i < model_.n(); ++i) {
    // (2.9); a joint already outside a bound (rounding) may not move further out
    lo[i] = dt > 0.0 ? std::min(0.0, (model_.q_min()(i) - q(i)) / dt) : -INFINITY;
    hi[i] = dt > 0.0 ? std::max(0.0, (model_.q_max()(i) - q(i)) / dt) : INFINITY;
    if (hold & (1u << i)) lo[i] = hi[i] = 0.0;
  }
  return Sns(q, x_dot, qd_pref, lo, hi, 0, qd, result);
}

int VelocitySolver::SolveScaled(const VectorXd& q, const VectorXd& x_dot, const VectorXd& qd_lo, const VectorXd& qd_hi,
                                VectorXd* qd, pcc_sns_result_t* result) {
  if (qd_lo.size() != model_.n() || qd_hi.size() != model_.n()) std::abort();
  return Sns(q, x_dot, nullptr, qd_lo.data(), qd_hi.data(), 1, qd, result);
}

int VelocitySolver::Correct(const VectorXd& x, double tol, int max_iter, VectorXd* q, int extra_steps,
                            unsigned hold) {
  // one Newton step; false if it cannot be taken
  auto step = [&](const VectorXd& e) {
    VectorXd dq;
    pcc_sns_result_t res;
    // dt = 1: the bounds (2.9) become q_min - q <= dq <= q_max - q
    if (Solve(*q, -e, 1.0, nullptr, &dq, &res, hold) != PCC_OK) return false;
    if (res.status == PCC_SNS_RANK_DEFICIENT) return false;
    *q += dq;
    return true;
  };
  for (int it = 0; it <= max_iter; ++it) {
    const VectorXd e = model_.TaskError(*q, x);
    if (e.norm() < tol) {
      for (int k = 0; k < extra_steps && step(model_.TaskError(*q, x)); ++k) {
      }
      return it;
    }
    if (it == max_iter || !step(e)) break;
  }
  return -1;
}

}  // namespace pcc
