#include "pcc_can_secoc.h"

#include "pcc_can_e2e.h"

enum { MAC_FULL = 32 };

static const uint64_t FV_SPAN = (uint64_t)1 << 32; /* values the wire's 32 bits tell apart */

uint64_t pcc_can_secoc_window_default(void) { return FV_SPAN / 2u; }

int pcc_can_secoc_applies(const pcc_can_cfg_t *cfg, const pcc_can_frame_t *f) {
  if (cfg == 0 || f == 0 || !cfg->auth || cfg->mode != PCC_CAN_FD) return 0;
  if ((f->flags & PCC_CAN_FLAG_FD) == 0) return 0;
  return f->id == (uint32_t)PCC_CAN_ID_SYNC || f->id == (uint32_t)(PCC_CAN_ID_STATE + PCC_CAN_NODE_ARM);
}

/* The message the MAC runs over; returns its length. */
static int mac_input(const pcc_can_frame_t *f, uint64_t fv, uint8_t *m) {
  int n = 0;
  m[n++] = (uint8_t)(f->id & 0xFFu);
  m[n++] = (uint8_t)((f->id >> 8) & 0x07u);
  m[n++] = f->len;
  for (int i = 0; i < 8; ++i) m[n++] = (uint8_t)((fv >> (8 * i)) & 0xFFu);
  const int end = f->len - PCC_CAN_SECOC_BYTES;
  for (int i = 2; i < end; ++i) m[n++] = f->data[i];
  return n;
}

static int frame_ok(const pcc_can_secoc_t *s, const pcc_can_frame_t *f) {
  /* 3 E2E bytes, at least one of payload, and the 12 of authentication */
  return s != 0 && s->mac != 0 && f != 0 && f->len >= 3 + 1 + PCC_CAN_SECOC_BYTES &&
         f->len <= PCC_CAN_MAX_LEN && (f->flags & PCC_CAN_FLAG_FD) != 0;
}

int pcc_can_secoc_protect(const pcc_can_secoc_t *s, uint64_t fv, pcc_can_frame_t *f) {
  if (!frame_ok(s, f)) return PCC_CAN_ERR_ARG;
  uint8_t m[PCC_CAN_SECOC_MSG_MAX];
  uint8_t mac[MAC_FULL];
  const int n = mac_input(f, fv, m);
  s->mac(s->user, m, n, mac);
  const int at = f->len - PCC_CAN_SECOC_BYTES;
  for (int i = 0; i < PCC_CAN_SECOC_FV_BYTES; ++i) f->data[at + i] = (uint8_t)((fv >> (8 * i)) & 0xFFu);
  for (int i = 0; i < PCC_CAN_SECOC_MAC_BYTES; ++i) f->data[at + PCC_CAN_SECOC_FV_BYTES + i] = mac[i];
  pcc_can_e2e_protect(f, f->data[2]); /* the counter stays; the checksum now covers FV and MAC */
  return PCC_CAN_OK;
}

uint32_t pcc_can_secoc_fv_low(const pcc_can_frame_t *f) {
  if (f == 0 || f->len < PCC_CAN_SECOC_BYTES || f->len > PCC_CAN_MAX_LEN) return 0;
  const int at = f->len - PCC_CAN_SECOC_BYTES;
  uint32_t v = 0;
  for (int i = 0; i < PCC_CAN_SECOC_FV_BYTES; ++i) v |= (uint32_t)f->data[at + i] << (8 * i);
  return v;
}

uint64_t pcc_can_secoc_reconstruct(uint64_t last, uint32_t low) {
  uint64_t d = ((uint64_t)low - (last & (FV_SPAN - 1u))) & (FV_SPAN - 1u);
  if (d == 0u) d = FV_SPAN; /* the same low bits: the next value that has them */
  return last + d;          /* wraps only after 2^64 - 2^32: never in practice */
}

int pcc_can_secoc_verify(const pcc_can_secoc_t *s, uint64_t last, uint64_t window,
                         const pcc_can_frame_t *f, uint64_t *fv) {
  if (!frame_ok(s, f) || fv == 0 || window < 1u || window > FV_SPAN) return PCC_CAN_ERR_ARG;
  const uint64_t v = pcc_can_secoc_reconstruct(last, pcc_can_secoc_fv_low(f));
  /* A value no later than last, or too far ahead, is refused before the MAC is computed. */
  if (v <= last || v - last > window) return PCC_CAN_ERR_FRESHNESS;
  uint8_t m[PCC_CAN_SECOC_MSG_MAX];
  uint8_t mac[MAC_FULL];
  const int n = mac_input(f, v, m);
  s->mac(s->user, m, n, mac);
  const int at = f->len - PCC_CAN_SECOC_MAC_BYTES;
  unsigned diff = 0; /* every byte compared: the time says nothing about where it differs */
  for (int i = 0; i < PCC_CAN_SECOC_MAC_BYTES; ++i) diff |= (unsigned)(mac[i] ^ f->data[at + i]);
  if (diff != 0u) return PCC_CAN_ERR_MAC;
  *fv = v;
  return PCC_CAN_OK;
}
