/* Bounds on what the runtime takes from outside (docs/security.md, docs/arm_format.md
 * runtime.input_limits): a task offset larger than its bound, or changing faster than its step
 * bound, and a joint state outside the arm's limits or moving faster than the arm can are
 * refused (never clamped: a clamped offset would still move the arm where nobody asked) and
 * counted by the runtime; refusals_hold refusals without a pause of refusals_window ticks
 * between them lead to HOLD, which lasts until they stop (a pause of refusals_window ticks). */
#ifndef PCC_INPUT_LIMITS_H
#define PCC_INPUT_LIMITS_H

#include <stdint.h>

#include "pcc_arm.h"
#include "pcc_rt_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  double offset_position;         /* |dx_p| bound, task units (L; rad for an orientation); default 0.01 */
  double offset_position_step;    /* |dx_p - dx_p in force| per tick since it was taken; default 0.0005 */
  double offset_compliance;       /* |dx_c| / |x_c| of the reference at that tick; default 0.2 */
  double offset_compliance_step;  /* the same of the change, per tick; default 0.01 */
  double state_margin_angle;      /* q_p may lie this far outside the joint limits, rad; default 0.1 */
  double state_margin_compliance; /* q_c within [qc_min / (1 + m), qc_max (1 + m)]; default 0.1 */
  double state_angle_rate;        /* |change of q_p| per second between taken states, rad/s; default 50 */
  double state_actuator_rate;     /* |change of phi| per second, rad/s; default 5 x the actuator rate bound */
  int32_t refusals_hold;          /* refusals in a run before HOLD; default 10 */
  int32_t refusals_window;        /* ticks without a refusal that end a run; default 100 */
} pcc_input_limits_t;

/* The defaults above; phi_rate_max is the largest actuator rate bound of the arm (rad/s). */
void pcc_input_limits_default(pcc_input_limits_t *lim, double phi_rate_max);

/* Every bound > 0 (infinite allowed, NaN not), refusals_hold and refusals_window >= 1. */
int pcc_input_limits_check(const pcc_input_limits_t *lim);

/* A change of offset is measured against the step bounds times the ticks since the offset in
 * force was taken, at most this many: an offset sent at 100 Hz or faster may change at the full
 * rate, a slower or first one at most by ten steps. */
enum { PCC_OFFSET_STEP_TICKS_MAX = 10 };

/* Whether offset dx (m_x entries, m_p of them position) may replace dx_now, taken ticks >= 1
 * ticks ago (counted up to PCC_OFFSET_STEP_TICKS_MAX), at a reference with compliance part x_c
 * (m_x - m_p entries). */
int pcc_input_limits_offset_ok(const pcc_input_limits_t *lim, int m_p, int m_x, const double *dx,
                               const double *dx_now, const double *x_c, int64_t ticks);

/* Whether joint state q, phi (2 n_p entries each) is within the arm's limits and, when
 * q_last / phi_last are given (the last taken state, ticks >= 1 ticks ago at dt_us), no faster
 * than the rate bounds. */
int pcc_input_limits_state_ok(const pcc_input_limits_t *lim, const pcc_arm_t *arm, const double *q,
                              const double *phi, const double *q_last, const double *phi_last,
                              int64_t ticks, int64_t dt_us);

#ifdef __cplusplus
}
#endif

#endif /* PCC_INPUT_LIMITS_H */
