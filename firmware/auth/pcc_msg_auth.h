/* Authenticated messages (docs/security.md): an LCM message with a trailer
 *
 *   payload (the LCM encoding, unchanged) | "PCA1" | sender (u32 BE) | seq (u64 BE) | tag (32)
 *
 * tag = HMAC-SHA256(key, "pcc-msg-auth-1" 0 | channel 0 | payload | "PCA1" | sender | seq)
 * (libsodium's crypto_auth_hmacsha256), so a message is bound to its channel and a receiver
 * without the key still decodes the payload (LCM decoders stop at the payload's end).
 *
 * Freshness: seq is the sender's clock in microseconds since the epoch, kept strictly
 * increasing (max(last + 1, now)). A receiver takes a message only if its tag verifies, its seq
 * lies within window_us of the receiver's clock, and, per sender, its seq is above the last one
 * taken from that sender: a recorded message replayed later is stale, one replayed at once is a
 * repeat. A sender not heard from for a window is forgotten (its old messages are stale anyway),
 * so restarted senders, which pick a new random id, do not fill the table. "Older than the
 * window" is measured from the latest clock reading the receiver has seen, so a clock stepping
 * back cannot make a forgotten sender's messages fresh again (until the clock catches up, every
 * message older than that is stale: the safe side). No heap. */
#ifndef PCC_MSG_AUTH_H
#define PCC_MSG_AUTH_H

#include <stdint.h>

#include "pcc_key_file.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
  PCC_AUTH_TAG_LEN = 32,
  PCC_AUTH_TRAILER_LEN = 4 + 4 + 8 + PCC_AUTH_TAG_LEN,
  PCC_AUTH_MAX_SENDERS = 16
};

/* Default freshness window: the clocks of sender and receiver must agree this closely. */
#define PCC_AUTH_WINDOW_US_DEFAULT 2000000

/* What pcc_msg_auth_open() says of a message: 0 taken, negative refused (and counted). */
typedef enum {
  PCC_AUTH_OK = 0,
  PCC_AUTH_ERR_ARG = -1,
  PCC_AUTH_ERR_SHORT = -2,   /* shorter than a trailer: truncated */
  PCC_AUTH_ERR_MISSING = -3, /* no trailer: an unauthenticated message */
  PCC_AUTH_ERR_TAG = -4,     /* tag does not verify: forged, altered, or another key */
  PCC_AUTH_ERR_REPLAY = -5,  /* seq not above the sender's last: repeated or reordered */
  PCC_AUTH_ERR_STALE = -6,   /* seq outside the window around now: old, replayed later, or clocks apart */
  PCC_AUTH_ERR_SENDERS = -7, /* more live senders than the table holds */
  PCC_AUTH_N_ERR = 8
} pcc_auth_err_t;

typedef struct {
  uint32_t id;
  uint64_t last_seq;
} pcc_auth_peer_t;

typedef struct {
  uint8_t key[PCC_KEY_LEN];
  uint32_t sender;   /* this side's id in what it seals */
  uint64_t seq;      /* last seq sealed */
  int64_t window_us;
  uint64_t now_max;  /* the latest receiver clock seen by open */
  int n_peers;
  pcc_auth_peer_t peers[PCC_AUTH_MAX_SENDERS];
  int64_t sealed, taken;
  int64_t refused[PCC_AUTH_N_ERR]; /* by -pcc_auth_err_t */
  int64_t refused_total;           /* their sum (a runtime's status may point here) */
} pcc_msg_auth_t;

/* sender 0: a random id. window_us > 0. Returns PCC_AUTH_OK or PCC_AUTH_ERR_ARG (also when
 * libsodium cannot start). */
int pcc_msg_auth_init(pcc_msg_auth_t *a, const uint8_t key[PCC_KEY_LEN], uint32_t sender, int64_t window_us);

/* Writes payload and trailer to out (cap bytes; out may be payload's buffer if it has room).
 * now_us: microseconds since the epoch. Returns the sealed length or PCC_AUTH_ERR_ARG. */
int pcc_msg_auth_seal(pcc_msg_auth_t *a, const char *channel, const void *payload, int len,
                      int64_t now_us, uint8_t *out, int cap);

/* Checks a received message; returns the payload length (the message without its trailer) or
 * a negative pcc_auth_err_t, counted in refused[]. */
int pcc_msg_auth_open(pcc_msg_auth_t *a, const char *channel, const void *buf, int len, int64_t now_us);

/* pcc_msg_auth_init with the key of a pcc-hmac-sha256 key file (pcc_key_file.h); the key is
 * wiped from the stack. PCC_KEY_OK, or a negative pcc_key_err_t with one line in why
 * (PCC_KEY_ERR_ARG also when libsodium cannot start). */
int pcc_msg_auth_init_file(pcc_msg_auth_t *a, const char *path, int64_t window_us, char *why, int cap);

/* The counts as "sealed N taken N refused N forged N replayed N stale N truncated N
 * unauthenticated N senders N" (the end lines of pcc-rt and pcc-sim). Returns out. */
char *pcc_msg_auth_counts(const pcc_msg_auth_t *a, char *out, int cap);

/* Short name of a result ("forged", "replayed", ...). */
const char *pcc_msg_auth_strerror(int err);

/* Microseconds since the epoch (CLOCK_REALTIME), the clock of seal and open. */
int64_t pcc_msg_auth_now_us(void);

#ifdef __cplusplus
}
#endif

#endif /* PCC_MSG_AUTH_H */
