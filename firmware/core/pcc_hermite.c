#include "pcc_hermite.h"

int pcc_hermite5(int n, double s0, const double *p0, const double *v0, const double *a0, double s1,
                 const double *p1, const double *v1, const double *a1, double s, double *p,
                 double *v, double *a) {
  if (n < 0 || p0 == 0 || v0 == 0 || a0 == 0 || p1 == 0 || v1 == 0 || a1 == 0 || p == 0 ||
      !(s1 > s0)) {
    return PCC_ERR_ARG;
  }
  const double h = s1 - s0, u = (s - s0) / h, inv_h = 1.0 / h;
  for (int i = 0; i < n; ++i) {
    const double c1 = h * v0[i], c2 = 0.5 * h * h * a0[i];
    const double d = p1[i] - p0[i] - c1 - c2, e = h * v1[i] - c1 - 2.0 * c2;
    const double f = h * h * a1[i] - 2.0 * c2;
    const double c3 = 10.0 * d - 4.0 * e + 0.5 * f, c4 = -15.0 * d + 7.0 * e - f;
    const double c5 = 6.0 * d - 3.0 * e + 0.5 * f;
    p[i] = p0[i] + u * (c1 + u * (c2 + u * (c3 + u * (c4 + u * c5))));
    if (v != 0) v[i] = (c1 + u * (2.0 * c2 + u * (3.0 * c3 + u * (4.0 * c4 + u * 5.0 * c5)))) * inv_h;
    if (a != 0) {
      a[i] = (2.0 * c2 + u * (6.0 * c3 + u * (12.0 * c4 + u * 20.0 * c5))) * inv_h * inv_h;
    }
  }
  return PCC_OK;
}
