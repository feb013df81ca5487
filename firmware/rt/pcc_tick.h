/* One runtime tick on the model core (docs/architecture.md, runtime tick steps 2-3):
 *   r      = x_dot_ref + K (x_ref + dx - f(q_cmd))            task velocity with feedback
 *   qd     = SNS(J(q_cmd), W(q_cmd), r, preferred q_dot_plan + K_null (q_plan - q_cmd), bounds)
 *            with task scaling: where the bounds do not admit r, J qd = s x_dot_ref - K e with the
 *            largest s in [0, 1] (the plan's direction kept, the feedback not scaled), started
 *            from the previous update's active set
 *   q_cmd += (q_plan_next - q_plan) + (qd - q_dot_plan) dt   (the plan's own step plus the
 *            correction, so a consistent plan is followed exactly rather than by Euler steps)
 *   phi    = h(q_cmd), rate limited against the last command, then clamped to the actuator range.
 * Feedforward (cfg.feedforward): STATIC is h of (2.24), (2.28): the springs hold the links
 * against gravity; DYNAMIC adds the torques of the planned motion and the actuators' lag,
 *   phi_des = h(q_cmd) + [q_c (tau(q_p, q_p_d, q_p_dd) - g(q_p) + b q_p_d); 0]   (pcc_dynamics.h)
 *   phi     = (phi_des,k + phi_des,k+1) / 2 + T_a (phi_des,k+1 - phi_des,k) / dt
 * (the constant command over a period that brings a first-order lag of time constant T_a from
 * phi_des,k to phi_des,k+1, to O((dt / T_a)^2)); NONE drops the gravity term (phi_p = q_p), for
 * contrast. min_compliance commands every VSA at its smallest compliance (and phi_p for it).
 * With no offset and a consistent plan (q_cmd = q_plan, f(q_plan) = x_ref, J q_dot_plan =
 * x_dot_ref) the correction is zero. Nothing is committed unless every value is finite, so
 * phi_cmd is always the last safe command. Freestanding: no heap, no I/O, no clock. */
#ifndef PCC_TICK_H
#define PCC_TICK_H

#include <stdint.h>

#include "pcc_arm.h"
#include "pcc_dynamics.h"
#include "pcc_rt_types.h"
#include "pcc_sns.h"

#ifdef __cplusplus
extern "C" {
#endif

/* QPs a scaled tick may spend on its scale after the first (pcc_sns.h): a bound on the tick's
 * time; the scale is then admissible, and the largest where they suffice (most ticks). */
enum { PCC_TICK_SCALE_PROBES = 8 };

typedef enum { PCC_TICK_W_ACTUATOR = 0, PCC_TICK_W_JOINT = 1 } pcc_tick_weight_t;
typedef enum {
  PCC_TICK_FF_STATIC = 0,   /* phi = h(q): gravity compensation as planned */
  PCC_TICK_FF_DYNAMIC = 1,  /* plus the planned motion's torques and the actuator lag */
  PCC_TICK_FF_NONE = 2      /* phi_p = q_p: no gravity compensation */
} pcc_tick_ff_t;

typedef struct {
  const pcc_arm_t *arm;         /* passed pcc_arm_init */
  int m_p;                      /* 2 or 3 */
  pcc_tick_weight_t weight;     /* W = J_phi^T J_phi (2.33) or I */
  double gain;                  /* K, 1/s, >= 0 */
  double null_gain;             /* K_null, 1/s, >= 0: pull towards the planned q */
  double qd_max[PCC_MAX_Q];     /* joint rate limits, |qd_i| <= qd_max[i] (> 0, may be inf) */
  double phi_min[PCC_MAX_Q];    /* actuator range, rad, finite */
  double phi_max[PCC_MAX_Q];
  double phi_rate[PCC_MAX_Q];   /* actuator rate limits, rad/s, finite, > 0 */
  pcc_tick_ff_t feedforward;
  int min_compliance;           /* 1: every VSA at its smallest compliance */
  pcc_link_inertia_t inertia;   /* DYNAMIC: the links' masses and inertias */
  double joint_damping;         /* DYNAMIC: b >= 0, normalized torque per rad/s */
  double actuator_lag_s;        /* DYNAMIC: T_a >= 0, first-order lag of every actuator, s */
} pcc_tick_cfg_t;

typedef struct {
  pcc_tick_cfg_t cfg;
  int n, m;                     /* n_q, m_x */
  double q_min[PCC_MAX_Q], q_max[PCC_MAX_Q];
  double q_cmd[PCC_MAX_Q];      /* integrated joint reference */
  double phi_cmd[PCC_MAX_Q];    /* last safe actuator command */
  double phi_des[PCC_MAX_Q];    /* actuator target at q_cmd (before the lag term and limits) */
  double task_error;            /* |f(q_cmd) - x_ref - dx| at the start of the last update */
  double correction;            /* |qd - q_dot_plan|_inf of the last update, per second */
  uint32_t saturated;           /* SNS saturation set of the last update */
  double task_scale;            /* SNS task scale of the last update: 1, or < 1 where the bounds
                                   did not admit x_dot_ref (direction kept, pcc_sns.h) */
  double corr_scale;            /* scale of the feedback term K e: 1 unless even it was scaled */
  uint64_t scaled_ticks;        /* updates so far whose task was scaled */
  signed char side[PCC_MAX_Q];  /* SNS active set of the last update: the next one starts there */
  uint32_t clamped;             /* actuators on a position or rate limit */
  int core_err;                 /* core error of the last failed update, PCC_OK otherwise */
  pcc_sns_status_t sns_status;
  /* workspace */
  pcc_mat_t J, W;
  pcc_sns_ws_t ws;
} pcc_tick_t;

/* q0: the plan's first configuration (n_q entries); the first command is h(q0) clamped. */
int pcc_tick_init(pcc_tick_t *tk, const pcc_tick_cfg_t *cfg, const double *q0);

/* The plan at this tick. */
typedef struct {
  const double *q;       /* n_q, planned q at this tick */
  const double *q_dot;   /* n_q, per second */
  const double *x;       /* m_x, task reference */
  const double *x_dot;   /* m_x, per second */
  const double *q_next;  /* n_q, planned q at the next tick; NULL: q + q_dot dt */
  const double *dx;      /* m_x, task offset; NULL for none */
  const double *q_dot_next;   /* DYNAMIC: n_q, planned velocity at the next tick; NULL: q_dot */
  const double *q_ddot_next;  /* DYNAMIC: n_q, planned acceleration there; NULL: zero */
} pcc_tick_ref_t;

/* One update over dt_us. On an error the state is unchanged. */
int pcc_tick_process(pcc_tick_t *tk, const pcc_tick_ref_t *ref, int64_t dt_us);

/* While the plan is paused (HOLD, FAULT): the command moves, within the rate limits, to the
 * static target at q_cmd (no motion terms), so the arm comes to rest at its reference. With the
 * STATIC or NONE feedforward that target is the last command: nothing changes. */
int pcc_tick_hold(pcc_tick_t *tk, int64_t dt_us);

#ifdef __cplusplus
}
#endif

#endif /* PCC_TICK_H */
