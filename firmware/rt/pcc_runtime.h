/* The runtime: one tick of the loop of docs/architecture.md over the plan player, the tick, the supervisor and
 * a transport. pcc_runtime_process() polls the transport, checks every received frame, advances
 * the supervisor, runs the tick while RUN (the plan pauses otherwise, and while a streamed plan
 * has not arrived far enough: HOLD with reason PLAN_DRY), and sends the actuator command and the
 * status. Clock reads and sleeping are the caller's (pcc_rt_main.c); timing
 * measured there comes back through pcc_runtime_timing(). No heap. */
#ifndef PCC_RUNTIME_H
#define PCC_RUNTIME_H

#include <stdint.h>

#include "pcc_input_limits.h"
#include "pcc_plan_player.h"
#include "pcc_supervisor.h"
#include "pcc_tick.h"
#include "pcc_transport.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  pcc_plan_player_t *player;
  const pcc_transport_ops_t *ops;
  void *tctx;
  pcc_tick_t tick;
  pcc_supervisor_t sup;
  int64_t tick_count;
  int64_t utime_us;
  int64_t plan_index;        /* next plan tick to play */
  pcc_plan_point_t cur;      /* the plan at plan_index */
  int64_t lead_ticks;        /* a streamed plan that ran dry resumes once it reaches this many
                                ticks ahead (or arrived whole); 0: as soon as the next tick is there */
  int dry;                   /* holding for a streamed plan */
  int64_t dry_ticks;
  int64_t last_state_seq, last_offset_seq;
  int have_offset;
  double offset[PCC_MAX_X];
  pcc_input_limits_t limits;
  int64_t offset_tick;       /* tick the offset in force was taken at */
  int have_state;            /* q_last, phi_last hold the last state taken, at tick state_tick */
  int64_t state_tick;
  double q_last[PCC_MAX_Q], phi_last[PCC_MAX_Q];
  int64_t dt_us;             /* of the tick being processed */
  int fresh, bad, refused, tick_failed, send_failed;  /* since the last tick */
  int32_t refused_run;       /* refusals since the last pause of limits.refusals_window ticks */
  int32_t quiet_ticks;       /* ticks since the last refusal */
  int64_t bad_frames, states_received, send_errors;
  int64_t offsets_refused, states_refused;
  const int64_t *auth_refused; /* NULL, or the transport's count of messages refused by authentication */
  /* timing, reported by the caller */
  int32_t compute_us, compute_max_us, late_us;
  int64_t deadline_misses;
  uint8_t tx[PCC_TRANSPORT_MAX_FRAME];
} pcc_runtime_t;

/* player: initialized on a complete plan, or a streamed one holding its first segment; the tick
 * starts at the plan's first q. ops->open() is the caller's. */
int pcc_runtime_init(pcc_runtime_t *rt, pcc_plan_player_t *player, const pcc_tick_cfg_t *tick_cfg,
                     const pcc_sup_cfg_t *sup_cfg, const pcc_transport_ops_t *ops, void *tctx);

/* Replaces the input limits (pcc_runtime_init sets pcc_input_limits_default for the tick's
 * actuator rate bounds). PCC_RT_ERR_ARG for limits pcc_input_limits_check refuses. */
int pcc_runtime_set_limits(pcc_runtime_t *rt, const pcc_input_limits_t *limits);

/* One tick of dt_us. Returns the supervisor state acted on, or a negative pcc_rt_err_t. */
int pcc_runtime_process(pcc_runtime_t *rt, int64_t dt_us);

/* Compute time of the last tick, wake lateness of the next, and whether the deadline was missed;
 * the next status message carries them. */
void pcc_runtime_timing(pcc_runtime_t *rt, int32_t compute_us, int32_t late_us, int missed);

/* A received frame (the transport's deliver callback; user is the runtime). */
void pcc_runtime_deliver(void *user, const char *channel, const void *buf, int len);

#ifdef __cplusplus
}
#endif

#endif /* PCC_RUNTIME_H */
