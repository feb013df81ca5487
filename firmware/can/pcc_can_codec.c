#include "pcc_can_codec.h"

#include <math.h>

#include "pcc_can_e2e.h"
#include "pcc_can_secoc.h"

enum {
  CLASSIC_PAYLOAD = 12, /* first payload bit after CRC-8 and the 4-bit counter */
  FD_PAYLOAD = 24,      /* after CRC-16 and the 8-bit counter */
  FD_CMD_BITS = 40,     /* per joint: phi_p, phi_c */
  FD_STATE_BITS = 60    /* per joint: q_p, phi_p, phi_c */
};

/* ---- bit fields, little-endian bit order ---- */

static void put_bits(uint8_t *d, int start, int len, uint32_t v) {
  for (int i = 0; i < len; ++i) {
    const int b = start + i;
    const uint8_t m = (uint8_t)(1u << (b & 7));
    if ((v >> i) & 1u) {
      d[b >> 3] = (uint8_t)(d[b >> 3] | m);
    } else {
      d[b >> 3] = (uint8_t)(d[b >> 3] & ~m);
    }
  }
}

static uint32_t get_bits(const uint8_t *d, int start, int len) {
  uint32_t v = 0;
  for (int i = 0; i < len; ++i) {
    const int b = start + i;
    v |= (uint32_t)((d[b >> 3] >> (b & 7)) & 1u) << i;
  }
  return v;
}

/* ---- fixed-point fields ---- */

pcc_can_field_t pcc_can_field(pcc_can_mode_t mode, int vsa) {
  pcc_can_field_t f;
  if (mode == PCC_CAN_FD) {
    f.bits = 20;
    f.shift = (uint8_t)(vsa ? 19 : 16);
  } else {
    f.bits = (uint8_t)(vsa ? 16 : 17);
    f.shift = (uint8_t)(vsa ? 15 : 13);
  }
  f.is_signed = (uint8_t)(vsa ? 0 : 1);
  return f;
}

static double raw_min(pcc_can_field_t f) {
  return f.is_signed ? -(double)(1u << (f.bits - 1)) : 0.0;
}

static double raw_max(pcc_can_field_t f) {
  return (double)((f.is_signed ? (1u << (f.bits - 1)) : (1u << f.bits)) - 1u);
}

double pcc_can_field_lsb(pcc_can_field_t f) { return 1.0 / (double)(1u << f.shift); }
double pcc_can_field_min(pcc_can_field_t f) { return raw_min(f) * pcc_can_field_lsb(f); }
double pcc_can_field_max(pcc_can_field_t f) { return raw_max(f) * pcc_can_field_lsb(f); }

int pcc_can_quantize(pcc_can_field_t f, double v, uint32_t *raw) {
  if (!isfinite(v)) return PCC_CAN_ERR_NONFINITE;
  const double x = v * (double)(1u << f.shift); /* exact: a power of two */
  /* Accept what rounds into the field; test before converting, so nothing can wrap. */
  if (!(x >= raw_min(f) - 0.5 && x < raw_max(f) + 0.5)) return PCC_CAN_ERR_RANGE;
  const int32_t r = (int32_t)floor(x + 0.5);
  *raw = (uint32_t)r & ((1u << f.bits) - 1u);
  return PCC_CAN_OK;
}

double pcc_can_dequantize(pcc_can_field_t f, uint32_t raw) {
  raw &= (1u << f.bits) - 1u;
  int32_t r = (int32_t)raw;
  if (f.is_signed && (raw >> (f.bits - 1)) != 0) r = (int32_t)(raw | ~((1u << f.bits) - 1u));
  return (double)r * pcc_can_field_lsb(f);
}

/* ---- frame sets ---- */

int pcc_can_cfg_check(const pcc_can_cfg_t *cfg) {
  if (cfg == 0 || (cfg->mode != PCC_CAN_CLASSIC && cfg->mode != PCC_CAN_FD) || cfg->n_p < 1 ||
      cfg->n_p > PCC_MAX_JOINTS || (cfg->auth != 0 && cfg->auth != 1)) {
    return PCC_CAN_ERR_ARG;
  }
  /* Authentication needs an FD frame with room for its 12 bytes. */
  if (cfg->auth && (cfg->mode != PCC_CAN_FD || cfg->n_p > PCC_CAN_SECOC_MAX_JOINTS)) {
    return PCC_CAN_ERR_ARG;
  }
  return PCC_CAN_OK;
}

static int groups(int n_p) { return (n_p + PCC_CAN_JOINTS_PER_BLOCK - 1) / PCC_CAN_JOINTS_PER_BLOCK; }

int pcc_can_fd_len(int bytes) {
  static const uint8_t lens[] = {12, 16, 20, 24, 32, 48, 64};
  if (bytes < 0) return -1;
  if (bytes <= 8) return bytes;
  for (int i = 0; i < (int)sizeof lens; ++i) {
    if (bytes <= lens[i]) return lens[i];
  }
  return -1;
}

int pcc_can_cmd_frames(const pcc_can_cfg_t *cfg) {
  if (pcc_can_cfg_check(cfg) != PCC_CAN_OK) return 0;
  return cfg->mode == PCC_CAN_FD ? 1 : 2 * groups(cfg->n_p);
}

int pcc_can_state_frames(const pcc_can_cfg_t *cfg) {
  if (pcc_can_cfg_check(cfg) != PCC_CAN_OK) return 0;
  return cfg->mode == PCC_CAN_FD ? 1 : cfg->n_p;
}

/* Freshness and MAC at the end of an authenticated FD frame. */
static int auth_bytes(const pcc_can_cfg_t *cfg) { return cfg->auth ? PCC_CAN_SECOC_BYTES : 0; }

int pcc_can_cmd_len(const pcc_can_cfg_t *cfg) {
  if (pcc_can_cfg_check(cfg) != PCC_CAN_OK) return 0;
  if (cfg->mode == PCC_CAN_CLASSIC) return PCC_CAN_CLASSIC_LEN;
  return pcc_can_fd_len((FD_PAYLOAD + FD_CMD_BITS * cfg->n_p + 7) / 8 + auth_bytes(cfg));
}

int pcc_can_state_len(const pcc_can_cfg_t *cfg) {
  if (pcc_can_cfg_check(cfg) != PCC_CAN_OK) return 0;
  if (cfg->mode == PCC_CAN_CLASSIC) return PCC_CAN_CLASSIC_LEN;
  return pcc_can_fd_len((FD_PAYLOAD + FD_STATE_BITS * cfg->n_p + 7) / 8 + auth_bytes(cfg));
}

static void frame_start(pcc_can_frame_t *f, uint32_t id, int len, int fd) {
  f->id = id;
  f->len = (uint8_t)len;
  f->flags = (uint8_t)(fd ? PCC_CAN_FLAG_FD | PCC_CAN_FLAG_BRS : 0);
  for (int i = 0; i < PCC_CAN_MAX_LEN; ++i) f->data[i] = 0;
}

/* Quantizes n values of one kind into raw; all or nothing. */
static int quantize_all(pcc_can_field_t f, const double *v, int n, uint32_t *raw) {
  for (int i = 0; i < n; ++i) {
    const int err = pcc_can_quantize(f, v[i], &raw[i]);
    if (err != PCC_CAN_OK) return err;
  }
  return PCC_CAN_OK;
}

/* Field widths of the angle and VSA kinds in this mode. */
static int width(pcc_can_mode_t mode, int vsa) { return pcc_can_field(mode, vsa).bits; }

/* Classic command block b: joints of group b / 2, phi_p (b even) or phi_c (b odd). */
static void classic_block(pcc_can_frame_t *f, int b, int n_p, const uint32_t *rp,
                          const uint32_t *rc, unsigned counter) {
  const int vsa = b & 1;
  const int first = (b / 2) * PCC_CAN_JOINTS_PER_BLOCK;
  const int w = width(PCC_CAN_CLASSIC, vsa);
  frame_start(f, b == 0 ? (uint32_t)PCC_CAN_ID_SYNC : (uint32_t)(PCC_CAN_ID_CMD + b),
              PCC_CAN_CLASSIC_LEN, 0);
  for (int k = 0; k < PCC_CAN_JOINTS_PER_BLOCK && first + k < n_p; ++k) {
    put_bits(f->data, CLASSIC_PAYLOAD + w * k, w, vsa ? rc[first + k] : rp[first + k]);
  }
  pcc_can_e2e_protect(f, counter);
}

int pcc_can_encode_cmd(const pcc_can_cfg_t *cfg, const pcc_can_cmd_t *cmd, pcc_can_frame_t *out) {
  if (pcc_can_cfg_check(cfg) != PCC_CAN_OK || cmd == 0 || out == 0) return PCC_CAN_ERR_ARG;
  const int n = cfg->n_p;
  if (cmd->n_q != 2 * n || cmd->tick < 0) return PCC_CAN_ERR_ARG;
  uint32_t rp[PCC_MAX_JOINTS], rc[PCC_MAX_JOINTS];
  int err = quantize_all(pcc_can_field(cfg->mode, 0), cmd->phi, n, rp);
  if (err == PCC_CAN_OK) err = quantize_all(pcc_can_field(cfg->mode, 1), cmd->phi + n, n, rc);
  if (err != PCC_CAN_OK) return err;
  const unsigned counter = (unsigned)(cmd->tick & (int64_t)(pcc_can_counter_mod(cfg->mode) - 1u));
  if (cfg->mode == PCC_CAN_CLASSIC) {
    const int frames = pcc_can_cmd_frames(cfg);
    for (int b = 0; b < frames; ++b) classic_block(&out[b], b, n, rp, rc, counter);
    return frames;
  }
  frame_start(&out[0], PCC_CAN_ID_SYNC, pcc_can_cmd_len(cfg), 1);
  for (int j = 0; j < n; ++j) {
    put_bits(out[0].data, FD_PAYLOAD + FD_CMD_BITS * j, 20, rp[j]);
    put_bits(out[0].data, FD_PAYLOAD + FD_CMD_BITS * j + 20, 20, rc[j]);
  }
  pcc_can_e2e_protect(&out[0], counter);
  return 1;
}

int pcc_can_encode_state(const pcc_can_cfg_t *cfg, const pcc_can_state_t *s, pcc_can_frame_t *out) {
  if (pcc_can_cfg_check(cfg) != PCC_CAN_OK || s == 0 || out == 0) return PCC_CAN_ERR_ARG;
  const int n = cfg->n_p;
  if (s->n_q != 2 * n || s->seq < 0) return PCC_CAN_ERR_ARG;
  const pcc_can_field_t fa = pcc_can_field(cfg->mode, 0), fv = pcc_can_field(cfg->mode, 1);
  uint32_t rq[PCC_MAX_JOINTS], rp[PCC_MAX_JOINTS], rc[PCC_MAX_JOINTS];
  int err = quantize_all(fa, s->q, n, rq);
  if (err == PCC_CAN_OK) err = quantize_all(fa, s->phi, n, rp);
  if (err == PCC_CAN_OK) err = quantize_all(fv, s->phi + n, n, rc);
  if (err != PCC_CAN_OK) return err;
  const unsigned counter = (unsigned)(s->seq & (int64_t)(pcc_can_counter_mod(cfg->mode) - 1u));
  if (cfg->mode == PCC_CAN_CLASSIC) {
    for (int j = 0; j < n; ++j) {
      pcc_can_frame_t *f = &out[j];
      frame_start(f, (uint32_t)(PCC_CAN_ID_STATE + j + 1), PCC_CAN_CLASSIC_LEN, 0);
      put_bits(f->data, CLASSIC_PAYLOAD, fa.bits, rq[j]);
      put_bits(f->data, CLASSIC_PAYLOAD + fa.bits, fa.bits, rp[j]);
      put_bits(f->data, CLASSIC_PAYLOAD + 2 * fa.bits, fv.bits, rc[j]);
      pcc_can_e2e_protect(f, counter);
    }
    return n;
  }
  frame_start(&out[0], PCC_CAN_ID_STATE + PCC_CAN_NODE_ARM, pcc_can_state_len(cfg), 1);
  for (int j = 0; j < n; ++j) {
    const int at = FD_PAYLOAD + FD_STATE_BITS * j;
    put_bits(out[0].data, at, 20, rq[j]);
    put_bits(out[0].data, at + 20, 20, rp[j]);
    put_bits(out[0].data, at + 40, 20, rc[j]);
  }
  pcc_can_e2e_protect(&out[0], counter);
  return 1;
}

static int node_ok(unsigned node) { return node >= 1 && node <= 0x7F; }

int pcc_can_encode_heartbeat(const pcc_can_heartbeat_t *hb, unsigned counter, pcc_can_frame_t *out) {
  if (hb == 0 || out == 0 || !node_ok(hb->node) || hb->state > 15) return PCC_CAN_ERR_ARG;
  if (hb->nmt != PCC_CAN_NMT_BOOTUP && hb->nmt != PCC_CAN_NMT_STOPPED &&
      hb->nmt != PCC_CAN_NMT_OPERATIONAL && hb->nmt != PCC_CAN_NMT_PREOPERATIONAL) {
    return PCC_CAN_ERR_ARG;
  }
  frame_start(out, (uint32_t)(PCC_CAN_ID_HEARTBEAT + hb->node), PCC_CAN_HEARTBEAT_LEN, 0);
  put_bits(out->data, 12, 4, hb->state);
  out->data[2] = hb->nmt;
  out->data[3] = hb->reason;
  pcc_can_e2e_protect(out, counter);
  return 1;
}

int pcc_can_encode_emcy(const pcc_can_emcy_t *e, unsigned counter, pcc_can_frame_t *out) {
  if (e == 0 || out == 0 || !node_ok(e->node) || e->joint > PCC_MAX_JOINTS) return PCC_CAN_ERR_ARG;
  frame_start(out, (uint32_t)(PCC_CAN_ID_EMCY + e->node), PCC_CAN_EMCY_LEN, 0);
  put_bits(out->data, 12, 4, e->joint);
  put_bits(out->data, 16, 16, e->code);
  out->data[4] = e->reg;
  put_bits(out->data, 40, 16, e->info);
  pcc_can_e2e_protect(out, counter);
  return 1;
}

/* ---- decoding ---- */

/* A node this arm's plant side uses: the joints (classic) or the arm controller (FD). */
static int plant_node(const pcc_can_cfg_t *cfg, unsigned node) {
  return cfg->mode == PCC_CAN_FD ? node == PCC_CAN_NODE_ARM : node >= 1 && node <= (unsigned)cfg->n_p;
}

static int known_node(const pcc_can_cfg_t *cfg, unsigned node) {
  return node == PCC_CAN_NODE_RT || plant_node(cfg, node);
}

static void msg_clear(pcc_can_msg_t *m, pcc_can_msg_kind_t kind, unsigned node) {
  m->kind = kind;
  m->node = (uint8_t)node;
  m->counter = 0;
  m->part = 0;
  m->mask_q = m->mask_p = m->mask_c = 0;
  for (int j = 0; j < PCC_MAX_JOINTS; ++j) m->q_p[j] = m->phi_p[j] = m->phi_c[j] = 0.0;
  m->hb.node = m->hb.nmt = m->hb.state = m->hb.reason = 0;
  m->emcy.node = m->emcy.joint = m->emcy.reg = 0;
  m->emcy.code = m->emcy.info = 0;
}

/* The kind, node, part, length and format an identifier has for this arm; 0 if unused. */
static int classify(const pcc_can_cfg_t *cfg, uint32_t id, pcc_can_msg_t *m, int *len, int *fd) {
  const unsigned node = id & 0x7Fu;
  const int classic = cfg->mode == PCC_CAN_CLASSIC;
  *fd = 0;
  *len = PCC_CAN_CLASSIC_LEN;
  if (id == PCC_CAN_ID_SYNC) {
    msg_clear(m, PCC_CAN_MSG_CMD, PCC_CAN_NODE_RT);
    *fd = !classic;
    *len = pcc_can_cmd_len(cfg);
    return 1;
  }
  switch (id & ~0x7Fu) {
    case PCC_CAN_ID_EMCY:
      if (!known_node(cfg, node)) return 0;
      msg_clear(m, PCC_CAN_MSG_EMCY, node);
      *len = PCC_CAN_EMCY_LEN;
      return 1;
    case PCC_CAN_ID_HEARTBEAT:
      if (!known_node(cfg, node)) return 0;
      msg_clear(m, PCC_CAN_MSG_HEARTBEAT, node);
      *len = PCC_CAN_HEARTBEAT_LEN;
      return 1;
    case PCC_CAN_ID_STATE:
      if (!plant_node(cfg, node)) return 0;
      msg_clear(m, PCC_CAN_MSG_STATE, node);
      m->part = (uint8_t)(classic ? node - 1 : 0);
      *fd = !classic;
      *len = pcc_can_state_len(cfg);
      return 1;
    case PCC_CAN_ID_CMD:
      if (!classic || node < 1 || node >= (unsigned)pcc_can_cmd_frames(cfg)) return 0;
      msg_clear(m, PCC_CAN_MSG_CMD, PCC_CAN_NODE_RT);
      m->part = (uint8_t)node;
      return 1;
    default:
      return 0;
  }
}

static void decode_cmd(const pcc_can_cfg_t *cfg, const uint8_t *d, pcc_can_msg_t *m) {
  const pcc_can_field_t fa = pcc_can_field(cfg->mode, 0), fv = pcc_can_field(cfg->mode, 1);
  if (cfg->mode == PCC_CAN_FD) {
    for (int j = 0; j < cfg->n_p; ++j) {
      m->phi_p[j] = pcc_can_dequantize(fa, get_bits(d, FD_PAYLOAD + FD_CMD_BITS * j, 20));
      m->phi_c[j] = pcc_can_dequantize(fv, get_bits(d, FD_PAYLOAD + FD_CMD_BITS * j + 20, 20));
    }
    m->mask_p = m->mask_c = (uint16_t)((1u << cfg->n_p) - 1u);
    return;
  }
  const int vsa = m->part & 1;
  const int first = (m->part / 2) * PCC_CAN_JOINTS_PER_BLOCK;
  const pcc_can_field_t f = vsa ? fv : fa;
  for (int k = 0; k < PCC_CAN_JOINTS_PER_BLOCK && first + k < cfg->n_p; ++k) {
    const double v = pcc_can_dequantize(f, get_bits(d, CLASSIC_PAYLOAD + f.bits * k, f.bits));
    if (vsa) {
      m->phi_c[first + k] = v;
      m->mask_c = (uint16_t)(m->mask_c | (1u << (first + k)));
    } else {
      m->phi_p[first + k] = v;
      m->mask_p = (uint16_t)(m->mask_p | (1u << (first + k)));
    }
  }
}

static void decode_state(const pcc_can_cfg_t *cfg, const uint8_t *d, pcc_can_msg_t *m) {
  const pcc_can_field_t fa = pcc_can_field(cfg->mode, 0), fv = pcc_can_field(cfg->mode, 1);
  const int fd = cfg->mode == PCC_CAN_FD;
  const int first = fd ? 0 : m->part;
  const int count = fd ? cfg->n_p : 1;
  for (int k = 0; k < count; ++k) {
    const int j = first + k;
    const int at = fd ? FD_PAYLOAD + FD_STATE_BITS * k : CLASSIC_PAYLOAD;
    m->q_p[j] = pcc_can_dequantize(fa, get_bits(d, at, fa.bits));
    m->phi_p[j] = pcc_can_dequantize(fa, get_bits(d, at + fa.bits, fa.bits));
    m->phi_c[j] = pcc_can_dequantize(fv, get_bits(d, at + 2 * fa.bits, fv.bits));
    m->mask_q = m->mask_p = m->mask_c = (uint16_t)(m->mask_q | (1u << j));
  }
}

int pcc_can_decode(const pcc_can_cfg_t *cfg, const pcc_can_frame_t *f, pcc_can_msg_t *m) {
  if (pcc_can_cfg_check(cfg) != PCC_CAN_OK || f == 0 || m == 0) return PCC_CAN_ERR_ARG;
  int len = 0, fd = 0;
  if (f->id > 0x7FFu || !classify(cfg, f->id, m, &len, &fd)) return PCC_CAN_ERR_ID;
  if (f->len != len || ((f->flags & PCC_CAN_FLAG_FD) != 0) != fd) return PCC_CAN_ERR_DLC;
  unsigned counter = 0;
  const int err = pcc_can_e2e_check(f, &counter);
  if (err != PCC_CAN_OK) return err;
  m->counter = (uint8_t)counter;
  const uint8_t *d = f->data;
  switch (m->kind) {
    case PCC_CAN_MSG_CMD: decode_cmd(cfg, d, m); break;
    case PCC_CAN_MSG_STATE: decode_state(cfg, d, m); break;
    case PCC_CAN_MSG_HEARTBEAT:
      m->hb.node = m->node;
      m->hb.state = (uint8_t)get_bits(d, 12, 4);
      m->hb.nmt = d[2];
      m->hb.reason = d[3];
      break;
    case PCC_CAN_MSG_EMCY:
      m->emcy.node = m->node;
      m->emcy.joint = (uint8_t)get_bits(d, 12, 4);
      m->emcy.code = (uint16_t)get_bits(d, 16, 16);
      m->emcy.reg = d[4];
      m->emcy.info = (uint16_t)get_bits(d, 40, 16);
      break;
  }
  return PCC_CAN_OK;
}
