// The instantaneous step of (2.10): SNS with the criterion's weight W(q) and the bounds (2.9),
// plus the Newton correction of sec. 2.4.1 done with the same solver so it respects the limits.
#pragma once

#include "model/model.h"

namespace pcc {

class VelocitySolver {
 public:
  VelocitySolver(const Model& model, Criterion criterion, VectorXd diagonal_weights = VectorXd());

  // W(q) of the criterion (n x n). Returns false if W is undefined (q_c <= 0).
  bool Weight(const VectorXd& q, MatrixXd* W) const;

  // qd solving (2.10) at q for task velocity x_dot, with (2.9) bounds for step dt (dt <= 0: no
  // bounds); qd_pref is the preferred velocity qd_N (may be nullptr). Coordinates in the bit
  // mask `hold` (on a limit) keep their value: both bounds zero. Returns the core error.
  int Solve(const VectorXd& q, const VectorXd& x_dot, double dt, const VectorXd* qd_pref,
            VectorXd* qd, pcc_sns_result_t* result, unsigned hold = 0);

  // SNS with task scaling (pcc_sns.h) inside the velocity bounds qd_lo, qd_hi (n each): the
  // largest fraction result->scale of x_dot those bounds admit at q, and its least-cost qd.
  int SolveScaled(const VectorXd& q, const VectorXd& x_dot, const VectorXd& qd_lo, const VectorXd& qd_hi,
                  VectorXd* qd, pcc_sns_result_t* result);

  // Newton iterations q <- q + dq with J dq = -(f(q) - x), minimum W-norm, limits respected.
  // Returns the number of iterations used, or -1 if |f(q) - x| did not drop below tol. Then
  // `extra_steps` more steps take the error from below tol to rounding, so that q no longer
  // depends on where within the tolerance the iteration stopped (a rank-deficient step ends them).
  // Coordinates in `hold` are not moved.
  int Correct(const VectorXd& x, double tol, int max_iter, VectorXd* q, int extra_steps = 0,
              unsigned hold = 0);

  const Model& model() const { return model_; }
  Criterion criterion() const { return criterion_; }

 private:
  // J(q), the criterion's W(q) and SNS with the given velocity bounds
  int Sns(const VectorXd& q, const VectorXd& x_dot, const VectorXd* qd_pref, const double* lo, const double* hi,
          int task_scaling, VectorXd* qd, pcc_sns_result_t* result);

  const Model& model_;
  Criterion criterion_;
  VectorXd diag_;
  ModelWorkspace ws_;
};

}  // namespace pcc
