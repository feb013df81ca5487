/* Signed plans (docs/security.md, docs/plan_format.md "Signature"). A signed plan log is
 *
 *   PCC_PLAN_HEADER, PCC_PLAN_SIGNATURE, PCC_PLAN_KNOT x knot_count
 *
 * Knot i carries next = h(i + 1), the SHA-256 of knot i + 1's encoding (32 zero bytes on the
 * last knot), so h(i) = SHA-256(encoding of knot i) covers every knot after it: a hash chain.
 * The pcc.plan_signature_t holds h(0) and an Ed25519 signature (libsodium) over
 *
 *   "pcc-plan-signature-1" 0 | SHA-256(header encoding) | h(0)
 *
 * A verifier checks the signature once, then each knot on arrival with one SHA-256 against the
 * hash the knot before it announced, so a streamed plan is checked knot by knot before a knot
 * reaches the store. No heap. */
#ifndef PCC_PLAN_SIGN_H
#define PCC_PLAN_SIGN_H

#include <stdint.h>

#include "pcc_key_file.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
  PCC_PLAN_HASH_LEN = 32,
  PCC_PLAN_SIG_LEN = 64,
  PCC_PLAN_MAX_TRUSTED = 8,
  PCC_PLAN_SIGN_WHY_LEN = 160
};

/* SHA-256 of a knot's encoding: the next hash its predecessor carries. */
void pcc_plan_knot_hash(const void *knot, int len, uint8_t out[PCC_PLAN_HASH_LEN]);

/* The signature over a header's encoding and h(0), with the signer's seed (a
 * pcc-ed25519-secret key). Returns 0, or -1 when libsodium cannot start. */
int pcc_plan_sign(const uint8_t seed[PCC_KEY_LEN], const void *header, int header_len,
                  const uint8_t chain_head[PCC_PLAN_HASH_LEN], uint8_t public_key[PCC_KEY_LEN],
                  uint8_t signature[PCC_PLAN_SIG_LEN]);

/* The public key of a seed. */
int pcc_plan_public_key(const uint8_t seed[PCC_KEY_LEN], uint8_t public_key[PCC_KEY_LEN]);

typedef enum {
  PCC_VERIFY_PASS = 1,    /* a header or knot that checks: hand it to the store */
  PCC_VERIFY_TAKEN = 0,   /* the signature, checked and kept */
  PCC_VERIFY_ERR = -1     /* refused; why holds one line */
} pcc_plan_verify_result_t;

typedef struct {
  int n_trusted;
  uint8_t trusted[PCC_PLAN_MAX_TRUSTED][PCC_KEY_LEN];
  int state;               /* 0 wait header, 1 wait signature, 2 knots, 3 failed */
  uint8_t header_hash[PCC_PLAN_HASH_LEN];
  uint8_t expect[PCC_PLAN_HASH_LEN]; /* h of the next knot */
  int64_t knots;           /* knots checked */
  uint8_t signer[PCC_KEY_LEN];
  char why[PCC_PLAN_SIGN_WHY_LEN];
} pcc_plan_verify_t;

/* n public keys (1 .. PCC_PLAN_MAX_TRUSTED). */
int pcc_plan_verify_init(pcc_plan_verify_t *v, const uint8_t (*keys)[PCC_KEY_LEN], int n);

/* One message of the plan log, in order, by channel (PCC_PLAN_HEADER, PCC_PLAN_SIGNATURE,
 * PCC_PLAN_KNOT; other channels are PCC_VERIFY_TAKEN and change nothing). After a refusal
 * every message is refused. */
int pcc_plan_verify_frame(pcc_plan_verify_t *v, const char *channel, const void *buf, int len);

#ifdef __cplusplus
}
#endif

#endif /* PCC_PLAN_SIGN_H */
