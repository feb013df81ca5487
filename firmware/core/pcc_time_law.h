/* Time law of a plan (docs/plan_format.md): the progress s(tau) in passes of the path at plan
 * time tau, with a smooth start from rest and a smooth stop,
 *   ds/dtau = sigma(tau) / D,  s(0) = 0,  s(T) = N,  T = N D + R,
 *   sigma(tau) = S(tau / R)          tau < R           (start)
 *              = 1                   R <= tau <= T - R
 *              = S((T - tau) / R)    tau > T - R       (stop)
 *   S(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7,
 * D the time per pass at full speed, R the ramp, N the passes. S has its first three
 * derivatives zero at both ends, so s(tau) has four continuous derivatives; its integral
 * I(u) = 7u^5 - 14u^6 + 10u^7 - 5/2 u^8 (I(1) = 1/2) gives s in closed form. A law without end
 * (N = PCC_TIME_LAW_FOREVER) runs at full speed after its start until pcc_time_law_stop() fixes
 * N. Freestanding, no heap. */
#ifndef PCC_TIME_LAW_H
#define PCC_TIME_LAW_H

#include <stdint.h>

#include "pcc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { PCC_TIME_LAW_FOREVER = -1 };

typedef struct {
  double pass_s;  /* D, s, > 0 */
  double ramp_s;  /* R, s, 0 <= R <= N D */
  int64_t turns;  /* N >= 1, or PCC_TIME_LAW_FOREVER until stopped */
  double total_s; /* T = N D + R; +inf without end */
} pcc_time_law_t;

/* Returns PCC_ERR_ARG unless D > 0 and finite, R >= 0 and finite, N >= 1 (or FOREVER) and
 * R <= N D (the ramps may meet, not overlap). */
int pcc_time_law_init(pcc_time_law_t *tl, double pass_s, double ramp_s, int64_t turns);

/* s, ds/dtau and d^2s/dtau^2 at tau (clamped to [0, T]); s_tau, s_tautau may be NULL. */
void pcc_time_law_eval(const pcc_time_law_t *tl, double tau, double *s, double *s_tau,
                       double *s_tautau);

/* Ends the law at the first whole pass whose stop ramp starts at or after tau (and after the
 * start ramp): N = max(ceil(tau / D), ceil(R / D), 1), so the stop ends where a pass ends.
 * A law that ends already keeps the smaller of its own N and that one. Returns the new T. */
double pcc_time_law_stop(pcc_time_law_t *tl, double tau);

/* S(u) and its integral I(u), u in [0, 1]. */
double pcc_smoothstep(double u);
double pcc_smoothstep_integral(double u);

#ifdef __cplusplus
}
#endif

#endif /* PCC_TIME_LAW_H */
