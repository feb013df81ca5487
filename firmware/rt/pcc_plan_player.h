/* Plan player: the plan at runtime tick k, from the store's knots and the time law
 * (docs/plan_format.md): plan time tau = k dt (the last tick exactly T), progress
 * s(tau) in passes (pcc_time_law.h), pass j = floor(s) and t = s - j for a periodic plan
 * (q + j w), then the quintic Hermite interpolant at t (or at s for a plan that holds every
 * pass) and the chain rule
 *   q_dot = q' s_tau,  q_ddot = q'' s_tau^2 + q' s_tautau,  x_dot = x' s_tau.
 * A periodic plan plays the header's turns, any other number, or without end until
 * pcc_plan_player_stop(), which ends it at rest where a pass ends. No heap, no clock. */
#ifndef PCC_PLAN_PLAYER_H
#define PCC_PLAN_PLAYER_H

#include <stdint.h>

#include "pcc_plan_store.h"
#include "pcc_time_law.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The plan at one tick (the plan's n_q / m_x entries are set). */
typedef struct {
  int64_t index;          /* plan tick */
  double tau;             /* plan time, s */
  double s;               /* progress in passes since the start */
  double t;               /* normalized task time in the pass, [0, 1] */
  double q[PCC_MAX_Q];
  double q_dot[PCC_MAX_Q];  /* per second */
  double q_ddot[PCC_MAX_Q]; /* per second^2 */
  double x[PCC_MAX_X];
  double x_dot[PCC_MAX_X];  /* per second */
} pcc_plan_point_t;

typedef struct {
  pcc_plan_store_t *plan;
  pcc_time_law_t law;
  int64_t dt_us;
  int64_t last;           /* the last tick: round(T / dt); INT64_MAX without end */
  int64_t hint;           /* segment of the last evaluation */
} pcc_plan_player_t;

/* plan: a complete store, or a streamed one whose header came. turns: 0 the plan's own, N >= 1
 * passes of a periodic plan, or PCC_TIME_LAW_FOREVER. PCC_RT_ERR_ARG for turns on a plan that
 * is not periodic (unless equal to its own). */
int pcc_plan_player_init(pcc_plan_player_t *pl, pcc_plan_store_t *plan, int64_t turns);

/* The plan at tick k >= 0 (past the last tick: the last, with zero velocity and acceleration).
 * A streamed plan releases the knots behind k. PCC_RT_ERR_DRY while a streamed plan has not
 * arrived as far. */
int pcc_plan_player_point(pcc_plan_player_t *pl, int64_t k, pcc_plan_point_t *out);

/* Whether the knots reach the plan at tick k (k past the end: all of them arrived). */
int pcc_plan_player_covers(const pcc_plan_player_t *pl, int64_t k);

/* Ends the plan at rest where a pass ends, with the stop ramp starting at tick k or later
 * (pcc_time_law_stop); returns the new last tick. */
int64_t pcc_plan_player_stop(pcc_plan_player_t *pl, int64_t k);

#ifdef __cplusplus
}
#endif

#endif /* PCC_PLAN_PLAYER_H */
