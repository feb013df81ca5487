/* Authenticated CAN FD frames in the style of AUTOSAR SecOC (docs/can.md, "Security"). Classic
 * frames have no room for a MAC; on CAN FD, with pcc_can_cfg_t.auth set, the SYNC (0x080) and
 * the STATE (0x181) end in 12 bytes of authentication after their payload and zero padding:
 *   len - 12 .. len - 9  freshness value, its low 32 bits, little-endian
 *   len - 8 .. len - 1   MAC: the first 8 bytes of HMAC-SHA256(key, m) with
 *                        m = [id & 0xFF, id >> 8, len, FV (64 bits, little-endian),
 *                             bytes 2 .. len - 13 (E2E counter, payload, padding)]
 * The E2E checksum (bytes 0..1) is computed last and covers both, so damage still shows as a
 * checksum fault and a forgery, which can carry a right checksum, as a MAC fault.
 *
 * Freshness: a 64-bit value per sender that only increases and never repeats, across restarts
 * too (the host's choice: max(last + 1, realtime clock in microseconds)). The receiver keeps the
 * last accepted value L and takes the smallest V > L whose low 32 bits are the frame's: V - L in
 * 1..2^32; beyond the window (default 2^31) the frame is stale or replayed (V - L = 2^32 is the
 * last frame again). Only a frame whose MAC verifies with V moves L.
 *
 * Freestanding: HMAC-SHA256 comes from the host through pcc_can_mac_fn; the key stays there. */
#ifndef PCC_CAN_SECOC_H
#define PCC_CAN_SECOC_H

#include <stdint.h>

#include "pcc_can_types.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
  PCC_CAN_SECOC_KEY_LEN = 32,   /* the shared key of HMAC-SHA256 */
  PCC_CAN_SECOC_FV_BYTES = 4,   /* freshness on the wire: low 32 bits */
  PCC_CAN_SECOC_MAC_BYTES = 8,  /* HMAC-SHA256 truncated to 64 bits */
  PCC_CAN_SECOC_BYTES = PCC_CAN_SECOC_FV_BYTES + PCC_CAN_SECOC_MAC_BYTES,
  PCC_CAN_SECOC_MAX_JOINTS = 6, /* 7 joints' state plus 12 bytes exceed 64 */
  PCC_CAN_SECOC_MSG_MAX = 3 + 8 + PCC_CAN_MAX_LEN
};

/* Default acceptance window of the freshness value, 2^31 (35.8 minutes of microseconds). */
uint64_t pcc_can_secoc_window_default(void);

/* HMAC-SHA256 of msg[0..len) with the host's key into out (32 bytes). */
typedef void (*pcc_can_mac_fn)(void *user, const uint8_t *msg, int len, uint8_t *out);

typedef struct {
  pcc_can_mac_fn mac;
  void *user; /* handed to mac, e.g. the key */
} pcc_can_secoc_t;

/* 1 if f (by id and FD flag) is a frame cfg authenticates: SYNC and STATE in FD mode with auth. */
int pcc_can_secoc_applies(const pcc_can_cfg_t *cfg, const pcc_can_frame_t *f);

/* Writes the freshness value fv and the MAC into the last 12 bytes of f, an authenticated frame
 * as the encoder wrote it, and its E2E checksum again. */
int pcc_can_secoc_protect(const pcc_can_secoc_t *s, uint64_t fv, pcc_can_frame_t *f);

/* The low 32 bits of the freshness value f carries (f->len >= 12). */
uint32_t pcc_can_secoc_fv_low(const pcc_can_frame_t *f);

/* Smallest value > last whose low 32 bits are low. */
uint64_t pcc_can_secoc_reconstruct(uint64_t last, uint32_t low);

/* Checks f's freshness against the last accepted value (window 1..2^32) and its MAC. PCC_CAN_OK
 * with *fv the full value; PCC_CAN_ERR_FRESHNESS (repeated, older or beyond the window) or
 * PCC_CAN_ERR_MAC. The caller moves its last value to *fv when it accepts the frame. */
int pcc_can_secoc_verify(const pcc_can_secoc_t *s, uint64_t last, uint64_t window,
                         const pcc_can_frame_t *f, uint64_t *fv);

#ifdef __cplusplus
}
#endif

#endif /* PCC_CAN_SECOC_H */
