/* Dual active-set QP after Goldfarb and Idnani, "A numerically stable dual method for solving
 * strictly convex quadratic programs", Math. Programming 27 (1983) 1-33; "GI" below.
 *
 * In GI's notation the constraints are s(x) = N^T x - b >= 0 and the iterate is an S-pair
 * (x, A): x minimizes f over the constraints in the active set A, with multipliers u >= 0 for the
 * inequalities in A. Each pass adds a violated constraint p (GI sec. 3, steps 1 and 2), possibly
 * after dropping some of A, and the dual objective increases. The operators H and N* of sec. 3
 * are kept, as in GI sec. 4, as J = L^-T Q and R from G = L L^T and L^-1 N = Q [R; 0]:
 *   d = J^T n+ = [d1; d2] (d1: the first q entries),  z = J2 d2,  r = R^-1 d1.
 * Constraint numbering: k < m is equality row k of CE, with normal CE[k] and s_k = CE[k] x + ce0_k;
 * k = m + 2 i is x_i - lo_i >= 0 (normal e_i), k = m + 2 i + 1 is hi_i - x_i >= 0 (normal -e_i). */
#include "pcc_qp.h"

#include <math.h>

#include "pcc_linalg.h"

/* n+ counts as a combination of the active normals when |d2| <= this * |J|_F |n+|: the rounding
 * error of J^T n+ is near 1e-16 |J|_F |n+|, so a dependent n+ never passes for a new direction. */
static const double QP_DEP_TOL = 1e-12;
/* s_k(x) < -QP_FEAS_TOL (1 + |bound|) is a violation. */
static const double QP_FEAS_TOL = 1e-12;

typedef struct {
  const pcc_mat_t *CE;
  const double *ce0;
  const double *lo;
  const double *hi;
  int n;            /* variables */
  int m;            /* equality constraints, active positions 0..m-1 once added */
  int q;            /* active constraints */
  double j_norm;    /* |L^-1|_F: rotations keep |J|_F */
  pcc_qp_ws_t *ws;
} qp_t;

/* The three outcomes of GI step 2(c) for a violated constraint. */
typedef enum { QP_ADDED, QP_DROPPED, QP_NO_STEP } qp_step_t;

static void constraint_normal(const qp_t *s, int k, double *nv) {
  for (int j = 0; j < s->n; ++j) nv[j] = 0.0;
  if (k < s->m) {
    for (int j = 0; j < s->n; ++j) nv[j] = s->CE->a[k][j];
  } else {
    const int i = (k - s->m) / 2;
    nv[i] = (((k - s->m) % 2) == 0) ? 1.0 : -1.0;
  }
}

static double constraint_value(const qp_t *s, int k, const double *x) {
  double v;
  if (k < s->m) {
    v = s->ce0[k];
    for (int j = 0; j < s->n; ++j) v += s->CE->a[k][j] * x[j];
  } else {
    const int i = (k - s->m) / 2;
    v = (((k - s->m) % 2) == 0) ? (x[i] - s->lo[i]) : (s->hi[i] - x[i]);
  }
  return v;
}

/* (a, b) <- (c a + s b, c b - s a): one Givens rotation, on a pair of rows or columns. */
static void rotate(double *a, double *b, double c, double sn) {
  const double t = *a;
  *a = c * t + sn * *b;
  *b = c * *b - sn * t;
}

/* Rotates columns j and j + 1 of J. */
static void rotate_columns(pcc_mat_t *J, int n, int j, double c, double sn) {
  for (int i = 0; i < n; ++i) rotate(&J->a[i][j], &J->a[i][j + 1], c, sn);
}

/* GI sec. 4: d = J^T n+, z = J2 d2 (the primal direction H n+), r = R^-1 d1 (the dual direction
 * N* n+). Returns |d2|; z and r are 0 where there is nothing to take them from. */
static double directions(const qp_t *s, const double *nv, double *d, double *z, double *r) {
  const pcc_mat_t *J = &s->ws->J;
  const pcc_mat_t *R = &s->ws->R;
  const int n = s->n;
  const int q = s->q;
  for (int j = 0; j < n; ++j) {
    double v = 0.0;
    for (int i = 0; i < n; ++i) v += J->a[i][j] * nv[i];
    d[j] = v;
  }
  double d2 = 0.0;
  for (int j = q; j < n; ++j) d2 += d[j] * d[j];
  for (int i = 0; i < n; ++i) {
    double v = 0.0;
    for (int j = q; j < n; ++j) v += J->a[i][j] * d[j];
    z[i] = v;
  }
  for (int i = q - 1; i >= 0; --i) {
    double v = d[i];
    for (int j = i + 1; j < q; ++j) v -= R->a[i][j] * r[j];
    r[i] = v / R->a[i][i];
  }
  return sqrt(d2);
}

/* GI sec. 4, adding n+ to the active set: rotations in the planes (j - 1, j), j = n - 1 .. q + 1,
 * turn d into [d1; delta; 0] and are applied to J (J <- J Q'); R gains the column [d1; delta]. */
static void factor_add(qp_t *s, double *d) {
  pcc_mat_t *J = &s->ws->J;
  pcc_mat_t *R = &s->ws->R;
  for (int j = s->n - 1; j > s->q; --j) {
    const double h = hypot(d[j - 1], d[j]);
    if (h > 0.0) {
      const double c = d[j - 1] / h;
      const double sn = d[j] / h;
      d[j - 1] = h;
      d[j] = 0.0;
      rotate_columns(J, s->n, j - 1, c, sn);
    }
  }
  for (int i = 0; i <= s->q; ++i) R->a[i][s->q] = d[i];
  s->q += 1;
  s->ws->n_added += 1;
}

/* GI sec. 4, dropping the active constraint at position k: without column k, R is upper
 * Hessenberg from column k on; rotations in the planes (j, j + 1) restore the triangle, and the
 * same rotations on J keep J^T N = [R; 0]. Positions after k (and the candidate's multiplier at
 * position q) move up by one. */
static void factor_drop(qp_t *s, int k) {
  pcc_mat_t *J = &s->ws->J;
  pcc_mat_t *R = &s->ws->R;
  const int q = s->q;
  for (int j = k; j < q; ++j) {
    s->ws->active[j] = s->ws->active[j + 1];
    s->ws->u[j] = s->ws->u[j + 1];
  }
  for (int j = k; j < q - 1; ++j) {
    for (int i = 0; i <= j + 1; ++i) R->a[i][j] = R->a[i][j + 1];
  }
  for (int i = 0; i < q; ++i) R->a[i][q - 1] = 0.0;
  for (int j = k; j < q - 1; ++j) {
    const double h = hypot(R->a[j][j], R->a[j + 1][j]);
    if (h > 0.0) {
      const double c = R->a[j][j] / h;
      const double sn = R->a[j + 1][j] / h;
      R->a[j][j] = h;
      R->a[j + 1][j] = 0.0;
      for (int col = j + 1; col < q - 1; ++col) rotate(&R->a[j][col], &R->a[j + 1][col], c, sn);
      rotate_columns(J, s->n, j, c, sn);
    }
  }
  s->q = q - 1;
  s->ws->n_dropped += 1;
}

/* GI step 0: the unconstrained minimum x = -G^-1 g0, J = L^-T, A empty. */
static int start(qp_t *s, const pcc_mat_t *G, const double *g0, double *x) {
  pcc_mat_t *J = &s->ws->J;
  pcc_mat_t *L = &s->ws->R; /* R is empty until the first constraint enters */
  const int n = s->n;
  const int err = pcc_cholesky(G, L);
  if (err != PCC_OK) return err;
  double e[PCC_MAX_QP_N];
  double col[PCC_MAX_QP_N];
  pcc_mat_set_zero(J, n, n);
  double fro = 0.0;
  for (int c = 0; c < n; ++c) {
    for (int i = 0; i < n; ++i) e[i] = (i == c) ? 1.0 : 0.0;
    pcc_solve_lower_transposed(L, e, col); /* L^T col = e_c */
    for (int i = 0; i < n; ++i) {
      J->a[i][c] = col[i];
      fro += col[i] * col[i];
    }
  }
  s->j_norm = sqrt(fro);
  pcc_mat_set_zero(L, n, n);
  for (int j = 0; j < n; ++j) { /* e = J^T g0, x = -J e */
    double v = 0.0;
    for (int i = 0; i < n; ++i) v += J->a[i][j] * g0[i];
    e[j] = v;
  }
  for (int i = 0; i < n; ++i) {
    double v = 0.0;
    for (int j = 0; j < n; ++j) v += J->a[i][j] * e[j];
    x[i] = -v;
  }
  s->q = 0;
  return PCC_OK;
}

static double norm_of(const double *v, int n) {
  double a = 0.0;
  for (int i = 0; i < n; ++i) a += v[i] * v[i];
  return sqrt(a);
}

/* Equalities enter first, each by a full step of either sign (t = -s_k / z^T n+), and never
 * leave: their multipliers are free, so step 2(b)(i) skips positions below m. Returns 0 when
 * CE[k] depends on the rows before it. */
static int add_equality(qp_t *s, int k, double *x) {
  double nv[PCC_MAX_QP_N];
  double d[PCC_MAX_QP_N];
  double z[PCC_MAX_QP_N];
  double r[PCC_MAX_QP_N];
  constraint_normal(s, k, nv);
  const double d2 = directions(s, nv, d, z, r);
  double zn = 0.0;
  for (int i = 0; i < s->n; ++i) zn += z[i] * nv[i];
  if (!(d2 > QP_DEP_TOL * s->j_norm * norm_of(nv, s->n)) || !(zn > 0.0)) return 0;
  const double t = -constraint_value(s, k, x) / zn;
  for (int i = 0; i < s->n; ++i) x[i] += t * z[i];
  for (int j = 0; j < s->q; ++j) s->ws->u[j] -= t * r[j];
  s->ws->u[s->q] = t;
  s->ws->active[s->q] = k;
  factor_add(s, d);
  return 1;
}

/* GI step 1: the most violated inactive bound, or -1 if x meets them all. */
static int most_violated(const qp_t *s, const double *x) {
  int p = -1;
  double worst = 0.0;
  for (int k = s->m; k < s->m + 2 * s->n; ++k) {
    const int i = (k - s->m) / 2;
    const double b = (((k - s->m) % 2) == 0) ? s->lo[i] : s->hi[i];
    int inactive = isfinite(b);
    for (int a = s->m; (a < s->q) && inactive; ++a) inactive = s->ws->active[a] != k;
    if (inactive) {
      const double v = constraint_value(s, k, x);
      if ((v < -QP_FEAS_TOL * (1.0 + fabs(b))) && (v < worst)) {
        worst = v;
        p = k;
      }
    }
  }
  return p;
}

/* GI step 2 once for p = active[q] with multiplier u[q] (u+ = (u; u_p)). */
static qp_step_t step(qp_t *s, double *x) {
  pcc_qp_ws_t *ws = s->ws;
  const int q = s->q;
  const int p = ws->active[q];
  double nv[PCC_MAX_QP_N];
  double d[PCC_MAX_QP_N];
  double z[PCC_MAX_QP_N];
  double r[PCC_MAX_QP_N];
  constraint_normal(s, p, nv);
  /* 2(a): step directions */
  const double d2 = directions(s, nv, d, z, r);
  /* 2(b)(i): the largest dual step that keeps the active inequalities' u >= 0; r_j at rounding
   * level counts as zero */
  double r_max = 0.0;
  for (int j = 0; j < q; ++j) {
    if (fabs(r[j]) > r_max) r_max = fabs(r[j]);
  }
  int l = -1;
  double t1 = INFINITY;
  for (int j = s->m; j < q; ++j) {
    if ((r[j] > QP_DEP_TOL * r_max) && ((ws->u[j] / r[j]) < t1)) {
      t1 = ws->u[j] / r[j];
      l = j;
    }
  }
  /* 2(b)(ii): the full step onto s_p = 0; none if n+ depends on the active normals */
  double t2 = INFINITY;
  double zn = 0.0;
  for (int i = 0; i < s->n; ++i) zn += z[i] * nv[i];
  if ((d2 > QP_DEP_TOL * s->j_norm) && (zn > 0.0)) t2 = -constraint_value(s, p, x) / zn;
  /* 2(c)(i): no step in primal or dual space, the constraints are inconsistent */
  if ((l < 0) && !isfinite(t2)) return QP_NO_STEP;
  /* 2(b)(iii), 2(c)(ii)/(iii): t = min(t1, t2); primal part only when t2 exists */
  const double t = (t2 <= t1) ? t2 : t1;
  if (isfinite(t2)) {
    for (int i = 0; i < s->n; ++i) x[i] += t * z[i];
  }
  for (int j = 0; j < q; ++j) ws->u[j] -= t * r[j];
  ws->u[q] += t;
  if (t2 <= t1) {
    factor_add(s, d); /* full step: p joins A, back to step 1 */
    return QP_ADDED;
  }
  ws->u[l] = 0.0;
  factor_drop(s, l); /* partial (or dual-only) step: drop, back to 2(a) */
  return QP_DROPPED;
}

int pcc_qp_solve(const pcc_mat_t *G, const double *g0, const pcc_mat_t *CE, const double *ce0,
                 const double *lo, const double *hi, double *x, signed char *side,
                 pcc_qp_status_t *status, pcc_qp_ws_t *ws) {
  if (status == 0) return PCC_ERR_ARG;
  *status = PCC_QP_INFEASIBLE;
  if ((G == 0) || (g0 == 0) || (lo == 0) || (hi == 0) || (x == 0) || (side == 0) || (ws == 0)) {
    return PCC_ERR_ARG;
  }
  ws->n_active = 0;
  ws->n_added = 0;
  ws->n_dropped = 0;
  const int n = G->rows;
  const int m = (CE != 0) ? CE->rows : 0;
  if ((n < 1) || (n > PCC_MAX_QP_N) || (G->cols != n) || (m < 0) || (m > PCC_MAX_X)) {
    return PCC_ERR_ARG;
  }
  if ((m > 0) && ((CE->cols != n) || (ce0 == 0))) return PCC_ERR_ARG;
  for (int i = 0; i < n; ++i) {
    if (!isfinite(g0[i]) || isnan(lo[i]) || isnan(hi[i])) return PCC_ERR_NONFINITE;
    for (int j = 0; j < n; ++j) {
      if (!isfinite(G->a[i][j])) return PCC_ERR_NONFINITE;
    }
  }
  for (int k = 0; k < m; ++k) {
    if (!isfinite(ce0[k])) return PCC_ERR_NONFINITE;
    for (int j = 0; j < n; ++j) {
      if (!isfinite(CE->a[k][j])) return PCC_ERR_NONFINITE;
    }
  }

  qp_t s = {CE, ce0, lo, hi, n, m, 0, 0.0, ws};
  const int err = start(&s, G, g0, x);
  if (err != PCC_OK) return err;
  for (int i = 0; i < n; ++i) {
    side[i] = 0;
    if ((lo[i] > hi[i]) || (isinf(lo[i]) && (lo[i] > 0.0)) || (isinf(hi[i]) && (hi[i] < 0.0))) {
      return PCC_OK; /* no x_i meets its bounds */
    }
  }
  for (int k = 0; k < m; ++k) {
    if (add_equality(&s, k, x) == 0) {
      *status = PCC_QP_DEPENDENT;
      return PCC_OK;
    }
  }

  for (int it = 0; it < PCC_QP_MAX_ITER; ++it) {
    const int p = most_violated(&s, x);
    if (p < 0) { /* step 1: x is feasible, so (x, A) is optimal */
      for (int a = m; a < s.q; ++a) {
        const int b = ws->active[a] - m;
        side[b / 2] = ((b % 2) == 0) ? -1 : 1;
      }
      ws->n_active = s.q;
      *status = PCC_QP_OPTIMAL;
      return PCC_OK;
    }
    ws->active[s.q] = p;
    ws->u[s.q] = 0.0;
    /* each pass drops one of the at most n active bounds or ends the search for p */
    qp_step_t res = QP_DROPPED;
    for (int pass = 0; (pass <= n) && (res == QP_DROPPED); ++pass) res = step(&s, x);
    if (res == QP_NO_STEP) return PCC_OK; /* infeasible */
    if (res != QP_ADDED) return PCC_ERR_NO_CONVERGE;
  }
  return PCC_ERR_NO_CONVERGE;
}
