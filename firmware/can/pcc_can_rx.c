#include "pcc_can_rx.h"

enum { AGE_CAP_US = 1000000000 }; /* ages stop growing here: far past every limit */

static int64_t age_add(int64_t age, int64_t dt) {
  return age > AGE_CAP_US - dt ? AGE_CAP_US : age + dt;
}

static unsigned modulus(const pcc_can_rx_t *rx) { return pcc_can_counter_mod(rx->cfg.can.mode); }

/* Silence after which a counter may have wrapped unseen: M/2 ticks. */
static int64_t silence_us(const pcc_can_rx_t *rx) {
  return (int64_t)(modulus(rx) / 2u) * rx->cfg.period_us;
}

static int peer_count(const pcc_can_rx_t *rx) {
  if (rx->cfg.role == PCC_CAN_ROLE_PLANT || rx->cfg.can.mode == PCC_CAN_FD) return 1;
  return rx->cfg.can.n_p;
}

/* Index of a peer node, or -1 for a node of the own side. The codec has checked the node. */
static int peer_index(const pcc_can_rx_t *rx, unsigned node) {
  if (rx->cfg.role == PCC_CAN_ROLE_PLANT) return node == PCC_CAN_NODE_RT ? 0 : -1;
  return node == PCC_CAN_NODE_RT ? -1 : (int)node - 1;
}

static int part_count(const pcc_can_rx_t *rx) {
  return rx->cfg.role == PCC_CAN_ROLE_PLANT ? pcc_can_cmd_frames(&rx->cfg.can)
                                            : pcc_can_state_frames(&rx->cfg.can);
}

static void seq_clear(pcc_can_seq_t *s) {
  s->valid = 0;
  s->last = 0;
}

static void zero(double *v, int n) {
  for (int i = 0; i < n; ++i) v[i] = 0.0;
}

int pcc_can_rx_init(pcc_can_rx_t *rx, const pcc_can_rx_cfg_t *cfg) {
  if (rx == 0 || cfg == 0 || pcc_can_cfg_check(&cfg->can) != PCC_CAN_OK ||
      (cfg->role != PCC_CAN_ROLE_RUNTIME && cfg->role != PCC_CAN_ROLE_PLANT) ||
      cfg->period_us < 1 || cfg->period_us > AGE_CAP_US / 256 || cfg->hb_timeout_us < 0) {
    return PCC_CAN_ERR_ARG;
  }
  if (cfg->can.auth && (cfg->secoc.mac == 0 || cfg->fv_window > 2u * pcc_can_secoc_window_default())) {
    return PCC_CAN_ERR_ARG;
  }
  rx->cfg = *cfg;
  for (int i = 0; i < PCC_MAX_JOINTS; ++i) {
    pcc_can_peer_t *p = &rx->peer[i];
    seq_clear(&p->hb_seq);
    seq_clear(&p->emcy_seq);
    p->hb_seen = p->hb_healthy = p->hb_timed_out = 0;
    p->hb_age_us = 0;
  }
  for (int i = 0; i < PCC_CAN_MAX_FRAMES; ++i) {
    seq_clear(&rx->seq[i]);
    rx->seq_age_us[i] = 0;
  }
  rx->asm_active = rx->asm_counter = 0;
  rx->asm_have = 0;
  zero(rx->asm_q_p, PCC_MAX_JOINTS);
  zero(rx->asm_phi_p, PCC_MAX_JOINTS);
  zero(rx->asm_phi_c, PCC_MAX_JOINTS);
  rx->have_last = rx->last_counter = 0;
  rx->sample = rx->since_us = 0;
  zero(rx->last_q, PCC_MAX_Q);
  rx->fv_last = cfg->fv_start;
  if (rx->cfg.fv_window == 0u) rx->cfg.fv_window = pcc_can_secoc_window_default();
  rx->state.utime = rx->state.seq = 0;
  rx->state.n_q = 0;
  zero(rx->state.q, PCC_MAX_Q);
  zero(rx->state.q_dot, PCC_MAX_Q);
  zero(rx->state.phi, PCC_MAX_Q);
  zero(rx->state.tau, PCC_MAX_JOINTS);
  rx->cmd.tick = 0;
  rx->cmd.n_q = 0;
  zero(rx->cmd.phi, PCC_MAX_Q);
  rx->hb.node = rx->hb.nmt = rx->hb.state = rx->hb.reason = 0;
  rx->emcy.node = rx->emcy.joint = rx->emcy.reg = 0;
  rx->emcy.code = rx->emcy.info = 0;
  const pcc_can_rx_stats_t none = {0};
  rx->stats = none;
  return PCC_CAN_OK;
}

/* Counts a refused frame; returns err. */
static int refuse(pcc_can_rx_t *rx, int err) {
  pcc_can_rx_stats_t *st = &rx->stats;
  switch (err) {
    case PCC_CAN_ERR_ID: st->unknown_id++; return err;
    case PCC_CAN_ERR_DLC: st->bad_dlc++; break;
    case PCC_CAN_ERR_CRC: st->bad_crc++; break;
    case PCC_CAN_ERR_REPEATED: st->repeated++; break;
    case PCC_CAN_ERR_REORDERED: st->reordered++; break;
    case PCC_CAN_ERR_MIXED: st->mixed++; break;
    case PCC_CAN_ERR_MAC: st->auth_mac++; return err;      /* never applied; no HOLD by itself */
    case PCC_CAN_ERR_FRESHNESS: st->auth_fresh++; return err;
    default: return err;
  }
  st->hold++;
  return err;
}

static int sequence(pcc_can_rx_t *rx, pcc_can_seq_t *s, unsigned counter) {
  const int lost = pcc_can_seq_check(s, counter, modulus(rx));
  if (lost < 0) return refuse(rx, lost);
  rx->stats.lost += lost;
  return PCC_CAN_OK;
}

static int take_heartbeat(pcc_can_rx_t *rx, pcc_can_peer_t *p, const pcc_can_msg_t *m) {
  const int err = sequence(rx, &p->hb_seq, m->counter);
  if (err != PCC_CAN_OK) return err;
  p->hb_seen = 1;
  p->hb_age_us = 0;
  p->hb_timed_out = 0;
  const int healthy = m->hb.nmt == PCC_CAN_NMT_OPERATIONAL && m->hb.state <= 1; /* INIT, RUN */
  if (p->hb_healthy && !healthy) {
    rx->stats.peer_fault++;
    rx->stats.hold++;
  }
  p->hb_healthy = (uint8_t)healthy;
  rx->hb = m->hb;
  return PCC_CAN_RX_HEARTBEAT;
}

static int take_emcy(pcc_can_rx_t *rx, pcc_can_peer_t *p, const pcc_can_msg_t *m) {
  const int err = sequence(rx, &p->emcy_seq, m->counter);
  if (err != PCC_CAN_OK) return err;
  if (m->emcy.code != PCC_CAN_EMCY_RESET) {
    rx->stats.emcy++;
    rx->stats.hold++;
  }
  rx->emcy = m->emcy;
  return PCC_CAN_RX_EMCY;
}

/* Moves the sample count to the tick with counter c; returns the ticks it advanced (0 first). */
static int64_t advance(pcc_can_rx_t *rx, unsigned c) {
  const unsigned mod = modulus(rx);
  int64_t step = 0;
  if (rx->have_last) {
    step = pcc_can_counter_diff(c, rx->last_counter, mod);
    if (rx->since_us >= silence_us(rx)) {
      /* The counter may have wrapped unseen: take the step nearest the elapsed ticks. */
      const int64_t ticks = (rx->since_us + rx->cfg.period_us / 2) / rx->cfg.period_us;
      if (ticks > step) step += ((ticks - step + mod / 2) / mod) * mod;
      if (step < 1) step = mod;
    }
    rx->sample += step;
  } else {
    rx->sample = c;
  }
  rx->have_last = 1;
  rx->last_counter = (uint8_t)c;
  rx->since_us = 0;
  return step;
}

static int finish_state(pcc_can_rx_t *rx, int64_t step) {
  const int n = rx->cfg.can.n_p;
  pcc_can_state_t *s = &rx->state;
  s->seq = rx->sample;
  s->utime = rx->sample * rx->cfg.period_us;
  s->n_q = 2 * n;
  zero(s->q, PCC_MAX_Q);
  zero(s->q_dot, PCC_MAX_Q);
  zero(s->phi, PCC_MAX_Q);
  zero(s->tau, PCC_MAX_JOINTS);
  for (int j = 0; j < n; ++j) {
    const double q_c = pcc_vsa_qc(&rx->cfg.vsa[j], rx->asm_phi_c[j]);
    s->q[j] = rx->asm_q_p[j];
    s->q[n + j] = q_c;
    s->phi[j] = rx->asm_phi_p[j];
    s->phi[n + j] = rx->asm_phi_c[j];
    /* A rigid joint (q_c = 0) has no deflection to tell its torque. */
    s->tau[j] = q_c > 0.0 ? (rx->asm_phi_p[j] - rx->asm_q_p[j]) / q_c : 0.0;
  }
  const double dt_s = (double)(step * rx->cfg.period_us) * 1e-6;
  for (int i = 0; i < 2 * n; ++i) {
    s->q_dot[i] = step > 0 ? (s->q[i] - rx->last_q[i]) / dt_s : 0.0;
    rx->last_q[i] = s->q[i];
  }
  return PCC_CAN_RX_STATE;
}

static int finish_cmd(pcc_can_rx_t *rx) {
  const int n = rx->cfg.can.n_p;
  rx->cmd.tick = rx->sample;
  rx->cmd.n_q = 2 * n;
  zero(rx->cmd.phi, PCC_MAX_Q);
  for (int j = 0; j < n; ++j) {
    rx->cmd.phi[j] = rx->asm_phi_p[j];
    rx->cmd.phi[n + j] = rx->asm_phi_c[j];
  }
  return PCC_CAN_RX_CMD;
}

static int take_cyclic(pcc_can_rx_t *rx, const pcc_can_msg_t *m) {
  const unsigned mod = modulus(rx);
  const int part = m->part;
  if (rx->seq[part].valid && rx->seq_age_us[part] >= silence_us(rx)) {
    seq_clear(&rx->seq[part]);
    rx->stats.resync++;
  }
  const int err = sequence(rx, &rx->seq[part], m->counter);
  if (err != PCC_CAN_OK) return err;
  rx->seq_age_us[part] = 0;
  const unsigned c = m->counter;
  if (rx->asm_active && c != rx->asm_counter) {
    if (pcc_can_counter_diff(c, rx->asm_counter, mod) > mod / 2) return refuse(rx, PCC_CAN_ERR_MIXED);
    rx->stats.incomplete++; /* a newer tick began before this one was whole */
    rx->asm_active = 0;
  }
  /* A frame of a finished tick cannot start one: its own sequence has seen that tick. */
  if (!rx->asm_active) {
    rx->asm_active = 1;
    rx->asm_counter = (uint8_t)c;
    rx->asm_have = 0;
  }
  for (int j = 0; j < rx->cfg.can.n_p; ++j) {
    const unsigned bit = 1u << j;
    if (m->mask_q & bit) rx->asm_q_p[j] = m->q_p[j];
    if (m->mask_p & bit) rx->asm_phi_p[j] = m->phi_p[j];
    if (m->mask_c & bit) rx->asm_phi_c[j] = m->phi_c[j];
  }
  rx->asm_have = (uint16_t)(rx->asm_have | (1u << part));
  if (rx->asm_have != (1u << part_count(rx)) - 1u) return PCC_CAN_RX_NONE;
  rx->asm_active = 0;
  const int64_t step = advance(rx, c);
  return rx->cfg.role == PCC_CAN_ROLE_PLANT ? finish_cmd(rx) : finish_state(rx, step);
}

int pcc_can_rx_frame(pcc_can_rx_t *rx, const pcc_can_frame_t *f) {
  if (rx == 0 || f == 0) return PCC_CAN_ERR_ARG;
  pcc_can_msg_t m;
  const int err = pcc_can_decode(&rx->cfg.can, f, &m);
  if (err != PCC_CAN_OK) return refuse(rx, err);
  int r = PCC_CAN_RX_NONE;
  const int plant = rx->cfg.role == PCC_CAN_ROLE_PLANT;
  const int peer = peer_index(rx, m.node);
  switch (m.kind) {
    case PCC_CAN_MSG_CMD:
    case PCC_CAN_MSG_STATE:
      if ((m.kind == PCC_CAN_MSG_CMD) != plant) {
        rx->stats.ignored++;
        return PCC_CAN_RX_NONE;
      }
      if (rx->cfg.can.auth) {
        /* Before the counter sequence: a forged or replayed frame must not move it. */
        uint64_t fv = 0;
        const int a = pcc_can_secoc_verify(&rx->cfg.secoc, rx->fv_last, rx->cfg.fv_window, f, &fv);
        if (a != PCC_CAN_OK) return refuse(rx, a);
        rx->fv_last = fv; /* the sender used it: it is spent whatever follows */
      }
      r = take_cyclic(rx, &m);
      break;
    case PCC_CAN_MSG_HEARTBEAT:
    case PCC_CAN_MSG_EMCY:
      if (peer < 0) {
        rx->stats.ignored++;
        return PCC_CAN_RX_NONE;
      }
      r = m.kind == PCC_CAN_MSG_HEARTBEAT ? take_heartbeat(rx, &rx->peer[peer], &m)
                                         : take_emcy(rx, &rx->peer[peer], &m);
      break;
  }
  if (r >= 0) rx->stats.accepted++;
  return r;
}

int pcc_can_rx_process(pcc_can_rx_t *rx, int64_t dt_us) {
  if (rx == 0 || dt_us < 0) return PCC_CAN_ERR_ARG;
  for (int i = 0; i < PCC_CAN_MAX_FRAMES; ++i) rx->seq_age_us[i] = age_add(rx->seq_age_us[i], dt_us);
  rx->since_us = age_add(rx->since_us, dt_us);
  int timeouts = 0;
  for (int i = 0; i < peer_count(rx); ++i) {
    pcc_can_peer_t *p = &rx->peer[i];
    if (!p->hb_seen || p->hb_timed_out) continue;
    p->hb_age_us = age_add(p->hb_age_us, dt_us);
    if (rx->cfg.hb_timeout_us > 0 && p->hb_age_us >= rx->cfg.hb_timeout_us) {
      p->hb_timed_out = 1;
      p->hb_healthy = 0;
      seq_clear(&p->hb_seq); /* its counter restarts wherever it is when it returns */
      rx->stats.hb_timeout++;
      rx->stats.hold++;
      timeouts++;
    }
  }
  return timeouts;
}
