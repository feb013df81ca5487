#include "pcc_runtime.h"

#include <math.h>
#include <string.h>

#include "pcc_actuator_cmd_t.h"
#include "pcc_joint_state_t.h"
#include "pcc_rt_status_t.h"
#include "pcc_task_offset_t.h"

static const double kZero[PCC_MAX_Q] = {0};

static int finite_n(const double *v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!isfinite(v[i])) return 0;
  }
  return 1;
}

int pcc_runtime_init(pcc_runtime_t *rt, pcc_plan_player_t *player, const pcc_tick_cfg_t *tick_cfg,
                     const pcc_sup_cfg_t *sup_cfg, const pcc_transport_ops_t *ops, void *tctx) {
  if (rt == 0 || player == 0 || player->plan == 0 || tick_cfg == 0 || sup_cfg == 0 || ops == 0 ||
      ops->poll == 0 || ops->send == 0) {
    return PCC_RT_ERR_ARG;
  }
  memset(rt, 0, sizeof *rt);
  int err = pcc_plan_player_point(player, 0, &rt->cur);
  if (err != PCC_RT_OK) return err;
  err = pcc_tick_init(&rt->tick, tick_cfg, rt->cur.q);
  if (err != PCC_RT_OK) return err;
  if (rt->tick.n != player->plan->n_q || rt->tick.m != player->plan->m_x) return PCC_RT_ERR_DIMS;
  err = pcc_supervisor_init(&rt->sup, sup_cfg);
  if (err != PCC_RT_OK) return err;
  rt->player = player;
  rt->ops = ops;
  rt->tctx = tctx;
  rt->last_state_seq = INT64_MIN;
  rt->last_offset_seq = INT64_MIN;
  rt->offset_tick = INT64_MIN / 2;
  double rate = 0.0;
  for (int i = 0; i < rt->tick.n; ++i) rate = fmax(rate, tick_cfg->phi_rate[i]);
  pcc_input_limits_default(&rt->limits, rate);
  rt->dt_us = 1;
  return PCC_RT_OK;
}

int pcc_runtime_set_limits(pcc_runtime_t *rt, const pcc_input_limits_t *limits) {
  if (rt == 0 || pcc_input_limits_check(limits) != PCC_RT_OK) return PCC_RT_ERR_ARG;
  rt->limits = *limits;
  return PCC_RT_OK;
}

/* ticks since tick t, at least 1 */
static int64_t since(const pcc_runtime_t *rt, int64_t t) {
  const int64_t d = rt->tick_count - t;
  return d >= 1 ? d : 1;
}

static void take_state(pcc_runtime_t *rt, const void *buf, int len) {
  pcc_joint_state_t s;
  const int n = rt->tick.n;
  if (pcc_joint_state_t_decode(buf, 0, len, &s) < 0 || s.n_q != n || s.seq <= rt->last_state_seq ||
      !finite_n(s.q, n) || !finite_n(s.q_dot, n) || !finite_n(s.phi, n) ||
      !finite_n(s.tau, n / 2)) {
    rt->bad++;
    return;
  }
  if (!pcc_input_limits_state_ok(&rt->limits, rt->tick.cfg.arm, s.q, s.phi, rt->have_state ? rt->q_last : 0,
                                 rt->have_state ? rt->phi_last : 0, since(rt, rt->state_tick), rt->dt_us)) {
    /* not taken: neither fresh nor a new last state, its seq not kept */
    rt->refused++;
    rt->states_refused++;
    return;
  }
  rt->last_state_seq = s.seq;
  rt->fresh = 1;
  rt->states_received++;
  rt->have_state = 1;
  rt->state_tick = rt->tick_count;
  memcpy(rt->q_last, s.q, (size_t)n * sizeof(double));
  memcpy(rt->phi_last, s.phi, (size_t)n * sizeof(double));
}

static void take_offset(pcc_runtime_t *rt, const void *buf, int len) {
  pcc_task_offset_t o;
  const int m = rt->tick.m;
  if (pcc_task_offset_t_decode(buf, 0, len, &o) < 0 || (o.n_x != m && o.n_x != 0) ||
      o.seq <= rt->last_offset_seq || !finite_n(o.dx, m)) {
    rt->bad++;
    return;
  }
  /* a cleared offset goes back to zero within the same bounds */
  if (!pcc_input_limits_offset_ok(&rt->limits, rt->tick.cfg.m_p, m, o.n_x != 0 ? o.dx : kZero, rt->offset,
                                  rt->cur.x + rt->tick.cfg.m_p, since(rt, rt->offset_tick))) {
    rt->refused++;
    rt->offsets_refused++;
    return;
  }
  rt->offset_tick = rt->tick_count;
  rt->last_offset_seq = o.seq;
  rt->have_offset = o.n_x != 0;
  for (int i = 0; i < m; ++i) rt->offset[i] = rt->have_offset ? o.dx[i] : 0.0;
}

void pcc_runtime_deliver(void *user, const char *channel, const void *buf, int len) {
  pcc_runtime_t *rt = (pcc_runtime_t *)user;
  if (rt == 0 || channel == 0 || buf == 0 || len < 0) return;
  if (strcmp(channel, PCC_CH_JOINT_STATE) == 0) {
    take_state(rt, buf, len);
  } else if (strcmp(channel, PCC_CH_TASK_OFFSET) == 0) {
    take_offset(rt, buf, len);
  }
}

void pcc_runtime_timing(pcc_runtime_t *rt, int32_t compute_us, int32_t late_us, int missed) {
  if (rt == 0) return;
  rt->compute_us = compute_us;
  if (compute_us > rt->compute_max_us) rt->compute_max_us = compute_us;
  rt->late_us = late_us;
  if (missed) rt->deadline_misses++;
}

/* Sends the len encoded bytes in rt->tx (len < 0: encoding failed). */
static int publish(pcc_runtime_t *rt, const char *channel, int len) {
  const int err = len > 0 ? rt->ops->send(rt->tctx, channel, rt->tx, len) : PCC_RT_ERR_IO;
  if (err != PCC_RT_OK) rt->send_errors++;
  return err;
}

static int send_command(pcc_runtime_t *rt, int state) {
  pcc_actuator_cmd_t c;
  memset(&c, 0, sizeof c);
  c.utime = rt->utime_us;
  c.tick = rt->tick_count;
  c.n_q = rt->tick.n;
  c.state = state;
  memcpy(c.phi, rt->tick.phi_cmd, (size_t)rt->tick.n * sizeof(double));
  memcpy(c.q_ref, rt->tick.q_cmd, (size_t)rt->tick.n * sizeof(double));
  c.clamped = (int32_t)rt->tick.clamped;
  return publish(rt, PCC_CH_ACTUATOR_CMD, pcc_actuator_cmd_t_encode(rt->tx, 0, (int)sizeof rt->tx, &c));
}

static int send_status(pcc_runtime_t *rt, int state, int64_t plan_index, double plan_s) {
  const pcc_plan_store_t *plan = rt->player->plan;
  const pcc_rt_status_t s = {
      .utime = rt->utime_us,
      .tick = rt->tick_count,
      .plan_index = plan_index,
      .plan_s = plan_s,
      .state = state,
      .reason = rt->dry && state == PCC_SUP_HOLD ? (int32_t)PCC_SUP_REASON_PLAN_DRY : (int32_t)rt->sup.reason,
      .compute_us = rt->compute_us,
      .compute_max_us = rt->compute_max_us,
      .late_us = rt->late_us,
      .deadline_misses = rt->deadline_misses,
      .saturated = (int32_t)rt->tick.saturated,
      .task_scale = rt->tick.task_scale,
      .scaled_ticks = (int64_t)rt->tick.scaled_ticks,
      .clamped = (int32_t)rt->tick.clamped,
      .task_error = rt->tick.task_error,
      .stale_ticks = rt->sup.stale,
      .bad_frames = rt->bad_frames,
      .plan_knots = (int32_t)(plan->loaded - plan->first),
      .dry_ticks = rt->dry_ticks,
      .offsets_refused = rt->offsets_refused,
      .states_refused = rt->states_refused,
      .auth_refused = rt->auth_refused != 0 ? *rt->auth_refused : 0,
  };
  return publish(rt, PCC_CH_RT_STATUS, pcc_rt_status_t_encode(rt->tx, 0, (int)sizeof rt->tx, &s));
}

/* Whether a streamed plan that ran dry may go on: the next tick is there and, with a lead,
 * the knots reach lead_ticks ahead or every knot arrived. */
static int plan_ready(const pcc_runtime_t *rt) {
  const int64_t k1 = rt->plan_index + 1;
  if (!pcc_plan_player_covers(rt->player, k1)) return 0;
  return rt->lead_ticks <= 0 || rt->player->plan->complete ||
         pcc_plan_player_covers(rt->player, k1 + rt->lead_ticks);
}

/* One RUN tick: the plan at the next tick, then the tick's update; the plan advances on
 * success. PCC_RT_ERR_DRY when a streamed plan has not arrived there. */
static int play(pcc_runtime_t *rt, int64_t dt_us) {
  if (rt->dry && !plan_ready(rt)) return PCC_RT_ERR_DRY;
  pcc_plan_point_t next;
  const int64_t last = rt->player->last, k = rt->plan_index;
  int err = pcc_plan_player_point(rt->player, k < last ? k + 1 : last, &next);
  if (err != PCC_RT_OK) return err;
  rt->dry = 0;
  /* at and past the last tick the last point is held still */
  const pcc_plan_point_t *p = &rt->cur;
  const int done = k >= last;
  const pcc_tick_ref_t ref = {p->q, done ? kZero : p->q_dot, p->x, done ? kZero : p->x_dot, next.q,
                              rt->have_offset ? rt->offset : 0, done ? kZero : next.q_dot,
                              done ? kZero : next.q_ddot};
  err = pcc_tick_process(&rt->tick, &ref, dt_us);
  if (err != PCC_RT_OK) return err;
  if (k < last) {
    rt->cur = next;
    rt->plan_index++;
  }
  return PCC_RT_OK;
}

int pcc_runtime_process(pcc_runtime_t *rt, int64_t dt_us) {
  if (rt == 0 || rt->player == 0 || dt_us < 1) return PCC_RT_ERR_ARG;
  rt->fresh = 0;
  rt->refused = 0;
  rt->dt_us = dt_us;
  rt->bad = rt->send_failed; /* a link that refused the last send counts as a bad frame */
  const int polled = rt->ops->poll(rt->tctx, pcc_runtime_deliver, rt);
  if (polled < 0) rt->bad++;
  rt->bad_frames += rt->bad;
  /* a run of refusals holds the arm until they pause for refusals_window ticks */
  if (rt->refused > 0) {
    rt->quiet_ticks = 0;
    rt->refused_run = rt->refused_run < INT32_MAX - rt->refused ? rt->refused_run + rt->refused : INT32_MAX;
  } else if (++rt->quiet_ticks >= rt->limits.refusals_window) {
    rt->quiet_ticks = 0;
    rt->refused_run = 0;
  }
  const pcc_sup_input_t in = {rt->fresh, rt->bad, rt->tick_failed, rt->refused_run >= rt->limits.refusals_hold};
  rt->tick_failed = 0;
  int state = pcc_supervisor_process(&rt->sup, &in, dt_us);
  if (state < 0) return state;

  const int64_t k = rt->plan_index;
  const double plan_s = rt->cur.s;
  if (state == PCC_SUP_RUN) {
    const int err = play(rt, dt_us);
    if (err == PCC_RT_ERR_DRY) {
      /* the stream is behind: hold where the plan is, resume once it caught up */
      rt->dry = 1;
      rt->dry_ticks++;
      state = PCC_SUP_HOLD;
      if (pcc_tick_hold(&rt->tick, dt_us) != PCC_RT_OK) rt->tick_failed = 1;
    } else if (err != PCC_RT_OK) {
      rt->tick_failed = 1;
    }
  } else if (state == PCC_SUP_HOLD || state == PCC_SUP_FAULT) {
    if (pcc_tick_hold(&rt->tick, dt_us) != PCC_RT_OK) rt->tick_failed = 1;
  }
  const int sent = send_command(rt, state);
  const int sent_status = send_status(rt, state, k, plan_s);
  rt->tick_count++;
  rt->utime_us += dt_us;
  rt->send_failed = sent != PCC_RT_OK || sent_status != PCC_RT_OK;
  return state;
}
