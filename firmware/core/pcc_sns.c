#include "pcc_sns.h"

#include <math.h>

/* Relative size below which a task row of J W^-1/2 counts as dependent on the earlier ones, and
 * the ratio of the factor's pivots (a lower bound of cond(J W^-1/2)) above which the range-space
 * path hands over to the rank-revealing one: the normal equations square the condition, so
 * near-singular J goes where the SVD sees the rank. */
#define SNS_TASK_DEP_TOL 1e-6
#define SNS_RANGE_COND_MAX 1e4
/* A joint held on a bound whose row is this close to the span of the others stalls the greedy
 * iteration (the free joints lose rank): the exact QP takes over. */
#define SNS_HOLD_DEP_TOL 1e-7

static const double kZero[PCC_MAX_Q] = {0};

/* The problem of one greedy solve: the task right-hand side and the preferred velocity. */
typedef struct {
  const pcc_sns_problem_t *p;
  const double *r;   /* m */
  const double *qn;  /* n */
  const double *wqn; /* n, W qn */
  double rcond;
  int no_exact;      /* 1: a stalled greedy iteration reports RANK_DEFICIENT without the QP */
} sns_task_t;

static double bound_of(const pcc_sns_problem_t *p, int i, int side) {
  return side > 0 ? p->qd_max[i] : (side < 0 ? p->qd_min[i] : 0.0);
}

/* most violated free joint (2.9), -1 if none; *side_out its side */
static int most_violated(const pcc_sns_problem_t *p, const signed char *side, const double *qd,
                         int n, signed char *side_out) {
  int worst = -1;
  double worst_amount = 0.0;
  for (int i = 0; i < n; ++i) {
    if (side[i] != 0) continue;
    const double lo = p->qd_min[i] - qd[i], hi = qd[i] - p->qd_max[i];
    const double tol = 1e-12 * (1.0 + fabs(qd[i]));
    const double amount = lo > hi ? lo : hi;
    if (amount > tol && amount > worst_amount) {
      worst = i;
      worst_amount = amount;
      *side_out = lo > hi ? -1 : 1;
    }
  }
  return worst;
}

/* Greedy saturation stalled: solve (2.10) exactly; qd keeps the greedy best effort if the QP
 * has no solution. */
static int exact_fallback(const sns_task_t *t, double *qd, pcc_sns_result_t *res,
                          pcc_sns_ws_t *ws) {
  const pcc_sns_problem_t *p = t->p;
  const int n = p->J->cols;
  if (t->no_exact) {
    res->status = PCC_SNS_RANK_DEFICIENT;
    return PCC_OK;
  }
  double g0[PCC_MAX_Q], ce0[PCC_MAX_X], x[PCC_MAX_Q];
  signed char side[PCC_MAX_Q];
  for (int i = 0; i < n; ++i) g0[i] = -t->wqn[i];
  for (int i = 0; i < p->J->rows; ++i) ce0[i] = -t->r[i];
  pcc_qp_status_t st;
  const int err = pcc_qp_solve(p->W, g0, p->J, ce0, p->qd_min, p->qd_max, x, side, &st, &ws->qp);
  if (err != PCC_OK && err != PCC_ERR_NO_CONVERGE) return err;
  if (err != PCC_OK || st != PCC_QP_OPTIMAL) {
    res->status = PCC_SNS_RANK_DEFICIENT;
    return PCC_OK;
  }
  res->fallback = 1;
  res->n_saturated = 0;
  for (int i = 0; i < n; ++i) {
    /* the active-set solution meets the bounds to rounding; pin them exactly */
    if (side[i] < 0) x[i] = p->qd_min[i];
    if (side[i] > 0) x[i] = p->qd_max[i];
    qd[i] = x[i];
    res->side[i] = side[i];
    res->n_saturated += side[i] != 0;
  }
  res->status = res->n_saturated > 0 ? PCC_SNS_SATURATED : PCC_SNS_FREE;
  return PCC_OK;
}

/* Rank-revealing greedy iteration: each step solves the reduced problem over the free joints
 * by the SVD of J_F W_FF^-1/2, the saturated ones held at their bounds (ERRATA 4). */
static int greedy_svd(const sns_task_t *t, double *qd, pcc_sns_result_t *res, pcc_sns_ws_t *ws) {
  const pcc_sns_problem_t *p = t->p;
  const pcc_mat_t *J = p->J, *W = p->W;
  const int m = J->rows, n = J->cols;
  res->path = PCC_SNS_PATH_SVD;
  for (int i = 0; i < n; ++i) res->side[i] = 0;
  for (int iter = 1; iter <= PCC_SNS_MAX_ITER; ++iter) {
    res->iterations = iter;
    res->solves++;
    int F[PCC_MAX_Q], nf = 0;
    double v[PCC_MAX_Q]; /* saturated velocities, 0 on free joints */
    for (int i = 0; i < n; ++i) {
      v[i] = bound_of(p, i, res->side[i]);
      if (res->side[i] == 0) F[nf++] = i;
      else if (!isfinite(v[i])) return PCC_ERR_ARG; /* cannot saturate at an infinite bound */
    }
    res->n_saturated = n - nf;
    if (nf == 0) { /* everything saturated: no freedom left for the task */
      for (int i = 0; i < n; ++i) qd[i] = v[i];
      res->rank.rank = 0;
      return exact_fallback(t, qd, res, ws);
    }
    /* min 1/2 z^T W_FF z - g_F^T z, g_F = [W qd_N]_F - W_FS v_S, s.t. J_F z = r - J_S v_S */
    double g[PCC_MAX_Q], r[PCC_MAX_X], z[PCC_MAX_Q], lambda[PCC_MAX_X];
    ws->J_F.rows = m;
    ws->J_F.cols = nf;
    ws->W_F.rows = nf;
    ws->W_F.cols = nf;
    for (int a = 0; a < nf; ++a) {
      double gv = t->wqn[F[a]];
      for (int b = 0; b < n; ++b) gv -= W->a[F[a]][b] * v[b];
      g[a] = gv;
      for (int b = 0; b < nf; ++b) ws->W_F.a[a][b] = W->a[F[a]][F[b]];
    }
    for (int i = 0; i < m; ++i) {
      double rv = t->r[i];
      for (int b = 0; b < n; ++b) rv -= J->a[i][b] * v[b];
      r[i] = rv;
      for (int a = 0; a < nf; ++a) ws->J_F.a[i][a] = J->a[i][F[a]];
    }
    const int err =
        pcc_wpinv_solve_linear(&ws->J_F, &ws->W_F, g, r, t->rcond, z, lambda, &res->rank, &ws->wp);
    if (err != PCC_OK) return err;
    for (int i = 0; i < n; ++i) qd[i] = v[i];
    for (int a = 0; a < nf; ++a) qd[F[a]] = z[a];
    if (res->rank.rank < m) {
      if (res->n_saturated == 0) { /* J itself is rank deficient */
        res->status = PCC_SNS_RANK_DEFICIENT;
        return PCC_OK;
      }
      return exact_fallback(t, qd, res, ws);
    }
    signed char s = 0;
    const int worst = most_violated(p, res->side, qd, n, &s);
    if (worst >= 0) {
      res->side[worst] = s;
      continue;
    }
    /* feasible: release a saturated joint whose bound does not hold the optimum back.
     * grad = W (qd - qd_N) - J^T lambda; at an upper bound the optimum needs grad <= 0. */
    int release = -1;
    double release_amount = 0.0, grad_scale = 0.0;
    double grad[PCC_MAX_Q];
    for (int i = 0; i < n; ++i) {
      double gv = 0.0;
      for (int b = 0; b < n; ++b) gv += W->a[i][b] * (qd[b] - t->qn[b]);
      for (int k = 0; k < m; ++k) gv -= J->a[k][i] * lambda[k];
      grad[i] = gv;
      if (fabs(gv) > grad_scale) grad_scale = fabs(gv);
    }
    for (int i = 0; i < n; ++i) {
      const double wrong = res->side[i] > 0 ? grad[i] : (res->side[i] < 0 ? -grad[i] : 0.0);
      if (wrong > 1e-9 * (1.0 + grad_scale) && wrong > release_amount) {
        release = i;
        release_amount = wrong;
      }
    }
    if (release >= 0) {
      res->side[release] = 0;
      continue;
    }
    res->status = res->n_saturated > 0 ? PCC_SNS_SATURATED : PCC_SNS_FREE;
    return PCC_OK;
  }
  return exact_fallback(t, qd, res, ws);
}

/* The joints held, in the order of their columns after the m task rows. */
typedef struct {
  int joint[PCC_MAX_Q];
  int count;
} held_t;

/* Holds joint i: appends e_i, refused (PCC_ERR_RANK, nothing appended) when it is nearly
 * dependent on the rows before it or would leave the factorization too ill-conditioned. */
static int append_hold(pcc_rs_t *f, int i) {
  int err = pcc_rs_append_unit(f, i, SNS_HOLD_DEP_TOL);
  if (err != PCC_OK) return err;
  double c_min, c_max;
  pcc_rs_pivots(f, &c_min, &c_max);
  if (c_max > SNS_RANGE_COND_MAX * c_min) {
    pcc_rs_truncate(f, f->p - 1);
    err = PCC_ERR_RANK;
  }
  return err;
}

/* Re-factors the held joints after the task rows; 0 if one of them became dependent. */
static int refactor_held(pcc_rs_t *f, int m, const held_t *h) {
  pcc_rs_truncate(f, m);
  for (int k = 0; k < h->count; ++k) {
    if (append_hold(f, h->joint[k]) != PCC_OK) return 0;
  }
  return 1;
}

/* Greedy iteration on the range-space factorization. Returns 1 when it settled the problem (*err
 * set), 0 when the task rows are too close to dependent for it (the caller takes greedy_svd). */
static int greedy_range(const sns_task_t *t, const signed char *side0, double *qd,
                        pcc_sns_result_t *res, pcc_sns_ws_t *ws, int *err) {
  const pcc_sns_problem_t *p = t->p;
  const int m = p->J->rows, n = p->J->cols;
  pcc_rs_t *f = &ws->rs;
  *err = pcc_rs_init(f, p->W);
  if (*err != PCC_OK) return 1;
  for (int i = 0; i < m; ++i) {
    if (pcc_rs_append(f, p->J->a[i], SNS_TASK_DEP_TOL) != PCC_OK) return 0;
  }
  double rmin, rmax;
  pcc_rs_pivots(f, &rmin, &rmax);
  if (rmax > SNS_RANGE_COND_MAX * rmin) return 0;
  res->path = PCC_SNS_PATH_RANGE;
  res->rank.rank = m;
  res->rank.sigma_min = rmin;
  res->rank.sigma_max = rmax;
  res->rank.cond = rmax / rmin;

  held_t h;
  h.count = 0;
  int swaps = 0;
  for (int i = 0; i < n; ++i) res->side[i] = 0;
  if (side0 != 0) {
    for (int i = 0; i < n; ++i) {
      if (side0[i] == 0 || !isfinite(bound_of(p, i, side0[i]))) continue;
      if (append_hold(f, i) != PCC_OK) { /* start afresh */
        for (int k = 0; k < h.count; ++k) res->side[h.joint[k]] = 0;
        h.count = 0;
        pcc_rs_truncate(f, m);
        break;
      }
      res->side[i] = side0[i] > 0 ? 1 : -1;
      h.joint[h.count++] = i;
    }
  }
  for (int iter = 1; iter <= PCC_SNS_MAX_ITER; ++iter) {
    res->iterations = iter;
    res->solves++;
    res->n_saturated = h.count;
    double b[PCC_MAX_Q], lambda[PCC_MAX_Q];
    for (int i = 0; i < m; ++i) b[i] = t->r[i];
    for (int k = 0; k < h.count; ++k) b[m + k] = bound_of(p, h.joint[k], res->side[h.joint[k]]);
    pcc_rs_solve(f, p->qd_pref, b, qd, lambda);
    /* the held joints sit on their bounds to rounding; pin them exactly */
    for (int k = 0; k < h.count; ++k) qd[h.joint[k]] = b[m + k];

    signed char s = 0;
    int worst = most_violated(p, res->side, qd, n, &s);
    if (worst < 0) { /* a candidate: judge it refined */
      const int refined = pcc_rs_refine(f, b, qd, lambda);
      if (refined < 0) { /* the normal equations lost it: the exact QP decides */
        *err = exact_fallback(t, qd, res, ws);
        return 1;
      }
      if (refined > 0) {
        for (int k = 0; k < h.count; ++k) qd[h.joint[k]] = b[m + k];
        worst = most_violated(p, res->side, qd, n, &s);
      }
    }
    if (worst >= 0) {
      if (append_hold(f, worst) != PCC_OK) {
        /* the free joints are used up: exchange the held joint whose bound binds least for
         * this one, once per joint at most; the checks above judge the result as any other */
        int q = -1;
        double q_bind = INFINITY;
        for (int k = 0; k < h.count && swaps < n - m + 1; ++k) {
          const double bind = res->side[h.joint[k]] > 0 ? -lambda[m + k] : lambda[m + k];
          if (bind < q_bind) {
            q = k;
            q_bind = bind;
          }
        }
        if (q >= 0) {
          res->side[h.joint[q]] = 0;
          h.joint[q] = worst;
          res->side[worst] = s;
          swaps++;
          if (refactor_held(f, m, &h)) continue;
        }
        res->side[worst] = s;
        res->n_saturated = h.count + 1;
        *err = exact_fallback(t, qd, res, ws);
        return 1;
      }
      res->side[worst] = s;
      h.joint[h.count++] = worst;
      continue;
    }
    /* feasible: release a held joint whose multiplier says the optimum lies inside its bound.
     * W (qd - qd_N) = J^T lambda_J + sum lambda_k e_k; at an upper bound it needs lambda_k <= 0 */
    int release = -1;
    double release_amount = 0.0, lambda_scale = 0.0;
    for (int k = 0; k < h.count; ++k) {
      if (fabs(lambda[m + k]) > lambda_scale) lambda_scale = fabs(lambda[m + k]);
    }
    for (int k = 0; k < h.count; ++k) {
      const double wrong = res->side[h.joint[k]] > 0 ? lambda[m + k] : -lambda[m + k];
      if (wrong > 1e-9 * (1.0 + lambda_scale) && wrong > release_amount) {
        release = k;
        release_amount = wrong;
      }
    }
    if (release >= 0) {
      res->side[h.joint[release]] = 0;
      for (int k = release; k + 1 < h.count; ++k) h.joint[k] = h.joint[k + 1];
      h.count--;
      if (!refactor_held(f, m, &h)) {
        res->n_saturated = h.count;
        *err = exact_fallback(t, qd, res, ws);
        return 1;
      }
      continue;
    }
    /* free joints within the violation tolerance of a bound: onto it */
    for (int i = 0; i < n; ++i) {
      if (qd[i] < p->qd_min[i]) qd[i] = p->qd_min[i];
      if (qd[i] > p->qd_max[i]) qd[i] = p->qd_max[i];
    }
    res->status = h.count > 0 ? PCC_SNS_SATURATED : PCC_SNS_FREE;
    *err = PCC_OK;
    return 1;
  }
  *err = exact_fallback(t, qd, res, ws);
  return 1;
}

/* One exact solve of (2.10) for the task right-hand side t->r. */
static int solve_task(const sns_task_t *t, const signed char *side0, double *qd,
                      pcc_sns_result_t *res, pcc_sns_ws_t *ws) {
  res->status = PCC_SNS_FREE;
  res->n_saturated = 0;
  res->fallback = 0;
  int err = PCC_OK;
  if (greedy_range(t, side0, qd, res, ws, &err)) return err;
  return greedy_svd(t, qd, res, ws);
}

/* The QP in (qd, s)
 *   min 1/2 (qd - qd_N)^T W (qd - qd_N) + kappa/2 s^2 - 1e3 kappa s
 *   s.t.  J qd - s d = c,  bounds,  s_min <= s <= 1,         kappa = max W_ii,
 * which pulls s towards 1; its qd is the least-cost one at its s. Returns 0 if no s in
 * [s_min, 1] is admissible; else *s_out, qd and res (status FREE / SATURATED, sides). */
static int admissible_scale(const sns_task_t *t, const double *c, const double *d, double s_min,
                            double *s_out, double *qd, pcc_sns_result_t *res, pcc_sns_ws_t *ws,
                            int *err) {
  const pcc_sns_problem_t *p = t->p;
  const int m = p->J->rows, n = p->J->cols;
  pcc_mat_t *G = &ws->J_F, *CE = &ws->W_F; /* free while no greedy solve runs */
  double g0[PCC_MAX_QP_N], ce0[PCC_MAX_X], lo[PCC_MAX_QP_N], hi[PCC_MAX_QP_N], y[PCC_MAX_QP_N];
  signed char side[PCC_MAX_QP_N];
  double kappa = 0.0;
  G->rows = G->cols = n + 1;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) G->a[i][j] = p->W->a[i][j];
    G->a[i][n] = G->a[n][i] = 0.0;
    g0[i] = -t->wqn[i];
    lo[i] = p->qd_min[i];
    hi[i] = p->qd_max[i];
    if (p->W->a[i][i] > kappa) kappa = p->W->a[i][i];
  }
  G->a[n][n] = kappa; /* some curvature, and a slope of -999 kappa at s = 1 still */
  g0[n] = -1e3 * kappa;
  lo[n] = s_min;
  hi[n] = 1.0;
  CE->rows = m;
  CE->cols = n + 1;
  for (int k = 0; k < m; ++k) {
    for (int j = 0; j < n; ++j) CE->a[k][j] = p->J->a[k][j];
    CE->a[k][n] = -d[k];
    ce0[k] = -c[k];
  }
  pcc_qp_status_t st;
  *err = pcc_qp_solve(G, g0, CE, ce0, lo, hi, y, side, &st, &ws->qp);
  res->solves++;
  if (*err == PCC_ERR_NO_CONVERGE) *err = PCC_OK;
  if (*err != PCC_OK || st != PCC_QP_OPTIMAL) return 0;
  res->fallback = 1;
  res->n_saturated = 0;
  for (int i = 0; i < n; ++i) {
    qd[i] = side[i] < 0 ? p->qd_min[i] : (side[i] > 0 ? p->qd_max[i] : y[i]);
    res->side[i] = side[i];
    res->n_saturated += side[i] != 0;
  }
  res->status = res->n_saturated > 0 ? PCC_SNS_SATURATED : PCC_SNS_FREE;
  *s_out = side[n] < 0 ? s_min : (side[n] > 0 ? 1.0 : y[n]);
  return 1;
}

/* Task scaling: the largest s in [0, 1] for which r = c + s d is admissible. The QP of
 * admissible_scale answers both whether some s >= s_min is admissible and, if so, with one that
 * its pull has moved up as far as the cost allows. The least cost at s is convex and piecewise
 * quadratic in s, so its slope at the largest s is finite and the pull usually stops there: the
 * next QP, from just above, then finds nothing, and that settles it. Where the pull stops short
 * (by little: near the largest s the cost is steep) the probes step up until one finds nothing
 * and then bisect the bracket, each admissible answer raising its lower end past the probe.
 * Returns PCC_OK with res->status RANK_DEFICIENT if no s is admissible. */
static int scale_task(const sns_task_t *whole, const double *c, const double *d, double *qd,
                      pcc_sns_result_t *res, pcc_sns_ws_t *ws, double *s_out) {
  const pcc_sns_problem_t *p = whole->p;
  const int n = p->J->cols;
  double qd_trial[PCC_MAX_Q];
  const sns_task_t t = {p, kZero, whole->qn, whole->wqn, whole->rcond, 0};
  double lo = 0.0, hi = 1.0;
  int err = PCC_OK;
  if (!admissible_scale(&t, c, d, 0.0, &lo, qd, res, ws, &err)) {
    res->status = PCC_SNS_RANK_DEFICIENT;
    return err;
  }
  pcc_sns_result_t trial = *res;
  /* probes step up from lo, 8 times further each while admissible, then bisect */
  double step = 0.5 * PCC_SNS_SCALE_TOL;
  int bracketed = 0;
  const int probes = p->scale_probes > 0 && p->scale_probes < PCC_SNS_SCALE_PROBES
                         ? p->scale_probes
                         : PCC_SNS_SCALE_PROBES;
  for (int k = 0; k < probes; ++k) {
    if (hi - lo <= PCC_SNS_SCALE_TOL) break;
    const double probe = !bracketed && lo + step < 0.5 * (lo + hi) ? lo + step : 0.5 * (lo + hi);
    step *= 8.0;
    double s = probe;
    trial.solves = res->solves;
    const int found = admissible_scale(&t, c, d, probe, &s, qd_trial, &trial, ws, &err);
    if (err != PCC_OK) return err;
    res->solves = trial.solves;
    if (!found) {
      hi = probe;
      bracketed = 1;
      continue;
    }
    lo = s;
    *res = trial;
    for (int i = 0; i < n; ++i) qd[i] = qd_trial[i];
  }
  res->scale_settled = hi - lo <= PCC_SNS_SCALE_TOL;
  *s_out = lo;
  return PCC_OK;
}

int pcc_sns_solve(const pcc_sns_problem_t *p, double *qd, pcc_sns_result_t *res,
                  pcc_sns_ws_t *ws) {
  if (p == 0 || p->J == 0 || p->W == 0 || p->x_dot == 0 || p->qd_min == 0 || p->qd_max == 0 ||
      qd == 0 || res == 0 || ws == 0) {
    return PCC_ERR_ARG;
  }
  const pcc_mat_t *J = p->J, *W = p->W;
  const int m = J->rows, n = J->cols;
  if (m < 1 || m > PCC_MAX_X || n < 1 || n > PCC_MAX_Q || W->rows != n || W->cols != n) {
    return PCC_ERR_ARG;
  }
  for (int i = 0; i < n; ++i) {
    if (isnan(p->qd_min[i]) || isnan(p->qd_max[i])) return PCC_ERR_NONFINITE;
    if (p->qd_min[i] > p->qd_max[i]) return PCC_ERR_ARG;
    if (p->qd_pref != 0 && !isfinite(p->qd_pref[i])) return PCC_ERR_NONFINITE;
    if (p->side0 != 0 && (p->side0[i] < -1 || p->side0[i] > 1)) return PCC_ERR_ARG;
  }
  if (p->scale_probes < 0) return PCC_ERR_ARG;
  int x_dot_zero = 1, corr_zero = 1;
  for (int i = 0; i < m; ++i) {
    if (!isfinite(p->x_dot[i])) return PCC_ERR_NONFINITE;
    if (p->x_corr != 0 && !isfinite(p->x_corr[i])) return PCC_ERR_NONFINITE;
    x_dot_zero = x_dot_zero && p->x_dot[i] == 0.0;
    corr_zero = corr_zero && (p->x_corr == 0 || p->x_corr[i] == 0.0);
  }
  const double rcond = p->rcond > 0.0 ? p->rcond : PCC_WPINV_RCOND;

  /* qd_N and W qd_N (the rank-revealing path and the QPs read them) */
  double wqn_buf[PCC_MAX_Q], r[PCC_MAX_X];
  const double *qn = kZero, *wqn = kZero;
  if (p->qd_pref != 0) {
    qn = p->qd_pref;
    for (int a = 0; a < n; ++a) {
      double v = 0.0;
      for (int b = 0; b < n; ++b) v += W->a[a][b] * qn[b];
      wqn_buf[a] = v;
    }
    wqn = wqn_buf;
  }
  const double *c = p->x_corr != 0 ? p->x_corr : kZero;
  for (int i = 0; i < m; ++i) r[i] = p->x_dot[i] + c[i];
  res->scale = 1.0;
  res->corr_scale = 1.0;
  res->scale_settled = 1;
  res->solves = 0;
  /* with scaling, a stalled greedy iteration goes straight to the QP in (qd, s), which also
   * answers for s = 1, the whole task */
  const int scale_x_dot = p->task_scaling && !x_dot_zero;
  const sns_task_t t = {p, r, qn, wqn, rcond, scale_x_dot};
  int err = solve_task(&t, p->side0, qd, res, ws);
  if (err != PCC_OK || !p->task_scaling || res->status != PCC_SNS_RANK_DEFICIENT) return err;
  if (res->n_saturated == 0 && res->rank.rank < m) return PCC_OK; /* J itself: nothing to scale */

  /* keep the whole task's best effort for the case that nothing is admissible */
  const pcc_sns_result_t whole = *res;
  double qd_whole[PCC_MAX_Q];
  for (int i = 0; i < n; ++i) qd_whole[i] = qd[i];
  double s = 0.0;
  if (scale_x_dot) { /* scale x_dot, the correction kept */
    err = scale_task(&t, c, p->x_dot, qd, res, ws, &s);
    if (err != PCC_OK) return err;
    if (res->status != PCC_SNS_RANK_DEFICIENT) {
      if (s < 1.0) {
        res->scale = s;
        res->status = PCC_SNS_SCALED;
      }
      return PCC_OK;
    }
  }
  if (!corr_zero) { /* no scale of x_dot admits the correction: scale it, x_dot dropped */
    err = scale_task(&t, kZero, c, qd, res, ws, &s);
    if (err != PCC_OK) return err;
    if (res->status != PCC_SNS_RANK_DEFICIENT) {
      res->scale = 0.0;
      res->corr_scale = s;
      res->status = s < 1.0 || !x_dot_zero ? PCC_SNS_SCALED : res->status;
      return PCC_OK;
    }
  }
  const int solves = res->solves;
  *res = whole;
  res->solves = solves;
  for (int i = 0; i < n; ++i) qd[i] = qd_whole[i];
  return PCC_OK;
}
