#include "pcc_transport_can.h"

#include <errno.h>
#include <sodium.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "pcc_actuator_cmd_t.h"
#include "pcc_joint_state_t.h"
#include "pcc_rt_status_t.h"

static int open_socketcan(void *user, const char *iface, pcc_can_mode_t mode, pcc_can_role_t role) {
  (void)user;
  return pcc_can_socket_open(iface, mode, role);
}

static uint64_t realtime_us(void *user) {
  (void)user;
  struct timespec ts;
  if (clock_gettime(CLOCK_REALTIME, &ts) != 0 || ts.tv_sec < 0) return 0;
  return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

/* pcc_can_mac_fn with the transport's key. */
static void hmac(void *user, const uint8_t *msg, int len, uint8_t *out) {
  (void)crypto_auth_hmacsha256(out, msg, (unsigned long long)len, (const uint8_t *)user);
}

uint64_t pcc_transport_can_fv_skew_us(void) { return pcc_can_secoc_window_default() / 2u; }

int pcc_transport_can_set_key(pcc_transport_can_t *t, const uint8_t key[PCC_CAN_SECOC_KEY_LEN]) {
  if (t == 0) return PCC_RT_ERR_ARG;
  t->key_error = 0;
  if (key == 0) {
    t->key_error = "no key";
  } else if (t->fd >= 0) {
    t->key_error = "the link is open already: set the key before open";
  } else if (t->rx_cfg.can.mode != PCC_CAN_FD) {
    t->key_error = "classic CAN frames (8 bytes) have no room for a MAC: authentication needs CAN FD";
  } else if (t->rx_cfg.can.n_p > PCC_CAN_SECOC_MAX_JOINTS) {
    t->key_error = "more than 6 joints leave no room for freshness and MAC in a 64-byte FD frame";
  }
  if (t->key_error != 0) return PCC_RT_ERR_ARG;
  if (sodium_init() < 0) {
    t->key_error = "libsodium did not initialise";
    return PCC_RT_ERR_IO;
  }
  memcpy(t->key, key, sizeof t->key);
  t->rx_cfg.can.auth = 1;
  t->rx_cfg.secoc.mac = hmac;
  t->rx_cfg.secoc.user = t->key;
  return PCC_RT_OK;
}

int pcc_transport_can_init(pcc_transport_can_t *t, const pcc_arm_t *arm, pcc_can_mode_t mode,
                           int64_t period_us) {
  if (t == 0 || arm == 0 || period_us < 1) return PCC_RT_ERR_ARG;
  memset(t, 0, sizeof *t);
  t->rx_cfg.can.mode = mode;
  t->rx_cfg.can.n_p = arm->n_joints;
  t->rx_cfg.role = PCC_CAN_ROLE_RUNTIME;
  t->rx_cfg.period_us = period_us;
  t->rx_cfg.hb_timeout_us = 250000;
  for (int j = 0; j < arm->n_joints && j < PCC_MAX_JOINTS; ++j) t->rx_cfg.vsa[j] = arm->vsa[j];
  t->hb_period_us = 100000;
  t->open_fn = open_socketcan;
  t->fv_clock = realtime_us;
  t->fd = -1;
  return pcc_can_cfg_check(&t->rx_cfg.can) == PCC_CAN_OK ? PCC_RT_OK : PCC_RT_ERR_ARG;
}

static int can_open(void *ctx, const char *iface) {
  pcc_transport_can_t *t = (pcc_transport_can_t *)ctx;
  if (t == 0 || iface == 0 || t->open_fn == 0) return PCC_RT_ERR_ARG;
  if (t->rx_cfg.can.auth) {
    if (t->fv_clock == 0) return PCC_RT_ERR_ARG;
    /* Freshness only grows: from the clock, so a restart does not repeat a value. */
    const uint64_t now = t->fv_clock(t->fv_clock_user);
    const uint64_t skew = pcc_transport_can_fv_skew_us();
    t->rx_cfg.fv_start = now > skew ? now - skew : 0u;
    if (t->fv_next < now) t->fv_next = now;
  }
  if (pcc_can_rx_init(&t->rx, &t->rx_cfg) != PCC_CAN_OK) return PCC_RT_ERR_ARG;
  const int fd = t->open_fn(t->open_user, iface, t->rx_cfg.can.mode, t->rx_cfg.role);
  if (fd < 0) {
    t->open_errno = -fd;
    return PCC_RT_ERR_IO;
  }
  t->fd = fd;
  t->last_hold = 0;
  return PCC_RT_OK;
}

static void error_frame(pcc_transport_can_t *t, const pcc_can_errframe_t *e) {
  t->stats.err_frames++;
  t->last_err = *e;
  if (e->restarted || e->active) {
    t->stats.restarted++;
    t->passive = 0;
    if (e->restarted) t->bus_off = 0;
  }
  if (e->bus_off) {
    t->stats.bus_off++;
    t->bus_off = 1;
  }
  if (e->passive) {
    t->stats.err_passive++;
    t->passive = 1;
  }
}

static void deliver_state(pcc_transport_can_t *t, pcc_transport_deliver_fn deliver, void *user) {
  const pcc_can_state_t *s = &t->rx.state;
  pcc_joint_state_t js;
  memset(&js, 0, sizeof js);
  js.utime = s->utime;
  js.seq = s->seq;
  js.n_q = s->n_q;
  memcpy(js.q, s->q, sizeof js.q);
  memcpy(js.q_dot, s->q_dot, sizeof js.q_dot);
  memcpy(js.phi, s->phi, sizeof js.phi);
  memcpy(js.tau, s->tau, sizeof js.tau);
  const int len = pcc_joint_state_t_encode(t->buf, 0, (int)sizeof t->buf, &js);
  if (len <= 0) return;
  t->stats.states++;
  if (deliver) deliver(user, PCC_CH_JOINT_STATE, t->buf, len);
}

static int can_poll(void *ctx, pcc_transport_deliver_fn deliver, void *user) {
  pcc_transport_can_t *t = (pcc_transport_can_t *)ctx;
  if (t == 0 || t->fd < 0) return PCC_RT_ERR_ARG;
  int delivered = 0, read_failed = 0;
  for (int i = 0; i < PCC_CAN_POLL_FRAMES; ++i) {
    pcc_can_frame_t f;
    pcc_can_errframe_t e;
    const int r = pcc_can_socket_read(t->fd, &f, &e);
    if (r == PCC_CAN_IO_NONE) break;
    if (r < 0) {
      t->stats.rx_err++;
      read_failed = 1;
      break;
    }
    if (r == PCC_CAN_IO_ERROR) {
      error_frame(t, &e);
    } else if (r == PCC_CAN_IO_OTHER) {
      t->stats.other_frames++;
    } else {
      t->stats.frames_rx++;
      if (pcc_can_rx_frame(&t->rx, &f) == PCC_CAN_RX_STATE) {
        deliver_state(t, deliver, user);
        delivered++;
      }
    }
  }
  (void)pcc_can_rx_process(&t->rx, t->rx_cfg.period_us); /* its arguments are valid here */
  t->stats.auth_refused = t->rx.stats.auth_mac + t->rx.stats.auth_fresh;
  const int hold = t->rx.stats.hold != t->last_hold || read_failed || t->bus_off || t->passive;
  t->last_hold = t->rx.stats.hold;
  if (hold) {
    t->stats.hold_polls++;
    return PCC_RT_ERR_IO;
  }
  return delivered;
}

/* Writes n frames; a full queue drops a frame (counted), any other error ends the send. */
static int write_frames(pcc_transport_can_t *t, const pcc_can_frame_t *f, int n) {
  for (int i = 0; i < n; ++i) {
    const int r = pcc_can_socket_write(t->fd, &f[i]);
    if (r == 0) {
      t->stats.frames_tx++;
    } else if (r == -EAGAIN || r == -EWOULDBLOCK || r == -ENOBUFS) {
      t->stats.tx_drop++;
    } else {
      t->stats.tx_err++;
      return PCC_RT_ERR_IO;
    }
  }
  return PCC_RT_OK;
}

static int send_cmd(pcc_transport_can_t *t, const void *buf, int len) {
  pcc_actuator_cmd_t c;
  if (pcc_actuator_cmd_t_decode(buf, 0, len, &c) < 0) return PCC_RT_ERR_DECODE;
  pcc_can_cmd_t cmd;
  memset(&cmd, 0, sizeof cmd);
  cmd.tick = c.tick;
  cmd.n_q = c.n_q;
  if (c.n_q < 0 || c.n_q > PCC_MAX_Q) return PCC_RT_ERR_DIMS;
  memcpy(cmd.phi, c.phi, (size_t)c.n_q * sizeof(double));
  const int n = pcc_can_encode_cmd(&t->rx_cfg.can, &cmd, t->frames);
  if (n < 0) {
    t->stats.encode_err++;
    return n == PCC_CAN_ERR_NONFINITE ? PCC_RT_ERR_NONFINITE : PCC_RT_ERR_ARG;
  }
  if (t->rx_cfg.can.auth) {
    const uint64_t now = t->fv_clock(t->fv_clock_user);
    const uint64_t fv = now > t->fv_next ? now : t->fv_next;
    for (int i = 0; i < n; ++i) {
      if (pcc_can_secoc_protect(&t->rx_cfg.secoc, fv, &t->frames[i]) != PCC_CAN_OK) {
        t->stats.encode_err++;
        return PCC_RT_ERR_ARG;
      }
    }
    t->fv_next = fv + 1u;
  }
  return write_frames(t, t->frames, n);
}

static int send_status(pcc_transport_can_t *t, const void *buf, int len) {
  pcc_rt_status_t s;
  if (pcc_rt_status_t_decode(buf, 0, len, &s) < 0) return PCC_RT_ERR_DECODE;
  const int changed = !t->hb_sent || s.state != t->hb_state || s.reason != t->hb_reason;
  if (!changed && s.utime - t->hb_utime < t->hb_period_us) return PCC_RT_OK;
  const pcc_can_heartbeat_t hb = {PCC_CAN_NODE_RT, PCC_CAN_NMT_OPERATIONAL,
                                  (uint8_t)(s.state & 15), (uint8_t)(s.reason & 255)};
  if (pcc_can_encode_heartbeat(&hb, t->hb_counter, &t->frames[0]) != 1) {
    t->stats.encode_err++;
    return PCC_RT_ERR_ARG;
  }
  t->hb_counter++;
  t->hb_sent = 1;
  t->hb_state = s.state;
  t->hb_reason = s.reason;
  t->hb_utime = s.utime;
  t->stats.heartbeats_tx++;
  return write_frames(t, t->frames, 1);
}

static int can_send(void *ctx, const char *channel, const void *buf, int len) {
  pcc_transport_can_t *t = (pcc_transport_can_t *)ctx;
  if (t == 0 || t->fd < 0 || channel == 0 || buf == 0 || len < 0) return PCC_RT_ERR_ARG;
  if (strcmp(channel, PCC_CH_ACTUATOR_CMD) == 0) return send_cmd(t, buf, len);
  if (strcmp(channel, PCC_CH_RT_STATUS) == 0) return send_status(t, buf, len);
  return PCC_RT_OK; /* nothing else travels on the bus */
}

static void can_close(void *ctx) {
  pcc_transport_can_t *t = (pcc_transport_can_t *)ctx;
  if (t && t->fd >= 0) close(t->fd);
  if (t) t->fd = -1;
}

const pcc_transport_ops_t pcc_transport_can_ops = {"can", can_open, can_poll, can_send, can_close};
