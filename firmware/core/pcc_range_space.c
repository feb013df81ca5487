#include "pcc_range_space.h"

#include <math.h>

static double dmin(double a, double b) { return a < b ? a : b; }
static double dmax(double a, double b) { return a > b ? a : b; }

/* Four partial sums: the sizes here are 2..16, where one running sum is a chain of dependent
 * additions that leaves the FPU waiting. */
static inline double dot(const double *a, const double *b, int n) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += a[i] * b[i];
    s1 += a[i + 1] * b[i + 1];
    s2 += a[i + 2] * b[i + 2];
    s3 += a[i + 3] * b[i + 3];
  }
  for (; i < n; ++i) s0 += a[i] * b[i];
  return (s0 + s1) + (s2 + s3);
}

int pcc_rs_init(pcc_rs_t *f, const pcc_mat_t *W) {
  const int n = W->rows;
  if (n < 1 || n > PCC_MAX_Q || W->cols != n) return PCC_ERR_ARG;
  f->n = n;
  f->p = 0;
  int diagonal = 1;
  for (int i = 1; i < n && diagonal; ++i) { /* W is symmetric: its lower triangle says it */
    for (int j = 0; j < i; ++j) {
      if (W->a[i][j] != 0.0) {
        diagonal = 0;
        break;
      }
    }
  }
  f->diagonal = diagonal;
  double id[PCC_MAX_Q], d[PCC_MAX_Q];
  if (diagonal) {
    for (int i = 0; i < n; ++i) d[i] = W->a[i][i];
  } else {
    /* W = L D L^T, L unit lower: no square root on the chain from one row to the next */
    for (int i = 0; i < n; ++i) {
      double *li = f->L.a[i], t[PCC_MAX_Q]; /* t_j = l_ij d_j */
      double di = W->a[i][i];
      for (int j = 0; j < i; ++j) {
        t[j] = W->a[i][j] - dot(t, f->L.a[j], j);
        li[j] = t[j] * id[j];
        di -= t[j] * li[j];
      }
      if (!(di > 0.0)) return PCC_ERR_NOT_PD; /* also rejects NaN */
      d[i] = di;
      id[i] = 1.0 / di;
    }
  }
  for (int i = 0; i < n; ++i) {
    if (!(d[i] > 0.0)) return PCC_ERR_NOT_PD;
    f->l[i] = sqrt(d[i]);
    f->il[i] = 1.0 / f->l[i];
  }
  return PCC_OK;
}

/* row p of B holds L^-1 a: factor it into C. bb_k = B_k . b for k < p if known, else NULL. */
static int append_row(pcc_rs_t *f, const double *bb_known, double dep_tol) {
  const int n = f->n, p = f->p;
  const double *b = f->B.a[p];
  double *c = f->C.a[p], z[PCC_MAX_Q];
  const double bb = dot(b, b, n);
  if (!(bb > 0.0)) return PCC_ERR_RANK;
  double zc = 0.0;
  for (int k = 0; k < p; ++k) { /* C z = B b, row p of C = (D^-1 z)^T */
    const double bk = bb_known != 0 ? bb_known[k] : dot(f->B.a[k], b, n);
    z[k] = bk - dot(f->C.a[k], z, k);
    c[k] = z[k] * f->igd[k];
    zc += z[k] * c[k];
  }
  const double dp = bb - zc;
  if (!(dp > dep_tol * dep_tol * bb)) return PCC_ERR_RANK;
  f->gd[p] = dp;
  f->igd[p] = 1.0 / dp;
  f->p = p + 1;
  return PCC_OK;
}

/* b = D^-1/2 L^-1 b in place, b zero below `first` */
static void whiten(const pcc_rs_t *f, double *b, int first) {
  const int n = f->n;
  if (!f->diagonal) {
    for (int i = first + 1; i < n; ++i) {
      double v = b[i];
      for (int k = first; k < i; ++k) v -= f->L.a[i][k] * b[k];
      b[i] = v;
    }
  }
  for (int i = first; i < n; ++i) b[i] *= f->il[i];
}

int pcc_rs_append(pcc_rs_t *f, const double *a, double dep_tol) {
  const int n = f->n;
  if (f->p >= n) return PCC_ERR_RANK;
  double *b = f->B.a[f->p];
  for (int i = 0; i < n; ++i) b[i] = a[i];
  whiten(f, b, 0);
  return append_row(f, 0, dep_tol);
}

int pcc_rs_append_unit(pcc_rs_t *f, int i, double dep_tol) {
  const int n = f->n;
  if (i < 0 || i >= n) return PCC_ERR_ARG;
  if (f->p >= n) return PCC_ERR_RANK;
  double *b = f->B.a[f->p];
  for (int k = 0; k < n; ++k) b[k] = k == i ? 1.0 : 0.0;
  whiten(f, b, i);
  if (f->diagonal) { /* B b is column i of B times b_i */
    double bb[PCC_MAX_Q];
    for (int k = 0; k < f->p; ++k) bb[k] = f->B.a[k][i] * b[i];
    return append_row(f, bb, dep_tol);
  }
  return append_row(f, 0, dep_tol);
}

void pcc_rs_truncate(pcc_rs_t *f, int p) {
  if (p >= 0 && p < f->p) f->p = p;
}

void pcc_rs_pivots(const pcc_rs_t *f, double *c_min, double *c_max) {
  double lo = INFINITY, hi = 0.0;
  for (int k = 0; k < f->p; ++k) {
    lo = dmin(lo, f->gd[k]);
    hi = dmax(hi, f->gd[k]);
  }
  *c_min = sqrt(lo);
  *c_max = sqrt(hi);
}

/* t = (C D C^T)^-1 t in place */
static void gram_solve(const pcc_rs_t *f, double *t) {
  const int p = f->p;
  for (int k = 0; k < p; ++k) t[k] -= dot(f->C.a[k], t, k);
  for (int k = 0; k < p; ++k) t[k] *= f->igd[k];
  for (int k = p - 1; k >= 0; --k) {
    double v = t[k];
    for (int j = k + 1; j < p; ++j) v -= f->C.a[j][k] * t[j];
    t[k] = v;
  }
}

/* qd = L^-T D^-1/2 y */
static void to_qd(const pcc_rs_t *f, double *qd) {
  const int n = f->n;
  for (int i = 0; i < n; ++i) qd[i] = f->y[i] * f->il[i];
  if (f->diagonal) return;
  for (int i = n - 1; i >= 0; --i) {
    double v = qd[i];
    for (int k = i + 1; k < n; ++k) v -= f->L.a[k][i] * qd[k];
    qd[i] = v;
  }
}

/* t = b - B y; lambda += (B B^T)^-1 t, y += B^T of it */
static void correct(pcc_rs_t *f, double *t) {
  gram_solve(f, t);
  for (int k = 0; k < f->p; ++k) {
    f->lambda[k] += t[k];
    const double *row = f->B.a[k];
    for (int i = 0; i < f->n; ++i) f->y[i] += row[i] * t[k];
  }
}

void pcc_rs_solve(pcc_rs_t *f, const double *qd_pref, const double *b, double *qd,
                  double *lambda) {
  const int n = f->n, p = f->p;
  double t[PCC_MAX_Q];
  for (int i = 0; i < n; ++i) { /* y = u = M^-1 W qd_pref = D^1/2 L^T qd_pref, W = M M^T */
    double v = 0.0;
    if (qd_pref != 0) {
      v = qd_pref[i];
      for (int k = i + 1; k < n && !f->diagonal; ++k) v += f->L.a[k][i] * qd_pref[k];
      v *= f->l[i];
    }
    f->y[i] = v;
  }
  for (int k = 0; k < p; ++k) {
    f->lambda[k] = 0.0;
    t[k] = qd_pref != 0 ? b[k] - dot(f->B.a[k], f->y, n) : b[k];
  }
  correct(f, t);
  to_qd(f, qd);
  if (lambda != 0) {
    for (int k = 0; k < p; ++k) lambda[k] = f->lambda[k];
  }
}

int pcc_rs_refine(pcc_rs_t *f, const double *b, double *qd, double *lambda) {
  const int p = f->p;
  double t[PCC_MAX_Q], b_max = 0.0, t_max = 0.0;
  for (int k = 0; k < p; ++k) {
    t[k] = b[k] - dot(f->B.a[k], f->y, f->n);
    b_max = dmax(b_max, fabs(b[k]));
    t_max = dmax(t_max, fabs(t[k]));
  }
  if (t_max <= PCC_RS_RESIDUAL_TOL * (1.0 + b_max)) return 0;
  correct(f, t);
  to_qd(f, qd);
  if (lambda != 0) {
    for (int k = 0; k < p; ++k) lambda[k] = f->lambda[k];
  }
  t_max = 0.0;
  for (int k = 0; k < p; ++k) t_max = dmax(t_max, fabs(b[k] - dot(f->B.a[k], f->y, f->n)));
  return t_max <= PCC_RS_ACCEPT_TOL * (1.0 + b_max) ? 1 : -1;
}
