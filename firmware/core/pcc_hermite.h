/* Quintic Hermite interpolation: the polynomial of degree 5 on [s0, s1] that takes value,
 * first and second derivative given at both ends (compact plans, docs/plan_format.md). With
 * h = s1 - s0, u = (s - s0) / h and
 *   c0 = p0,  c1 = h v0,  c2 = h^2 a0 / 2,
 *   d = p1 - c0 - c1 - c2,  e = h v1 - c1 - 2 c2,  f = h^2 a1 - 2 c2,
 *   c3 = 10 d - 4 e + f / 2,  c4 = -15 d + 7 e - f,  c5 = 6 d - 3 e + f / 2,
 * p(s) = sum c_k u^k; its error on a function with bounded sixth derivative is at most
 * h^6 max|p^(6)| / 46080. Freestanding, no heap. */
#ifndef PCC_HERMITE_H
#define PCC_HERMITE_H

#include "pcc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* n channels; p0, v0, a0 at s0 and p1, v1, a1 at s1 (each n entries, d/ds and d^2/ds^2);
 * s0 < s1, s in [s0, s1] (outside: extrapolated). p, v, a: value, d/ds and d^2/ds^2 at s (v, a
 * may be NULL). Returns PCC_ERR_ARG for a bad argument. */
int pcc_hermite5(int n, double s0, const double *p0, const double *v0, const double *a0, double s1,
                 const double *p1, const double *v1, const double *a1, double s, double *p,
                 double *v, double *a);

#ifdef __cplusplus
}
#endif

#endif /* PCC_HERMITE_H */
