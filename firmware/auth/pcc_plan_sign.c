#include "pcc_plan_sign.h"

#include <sodium.h>
#include <stdio.h>
#include <string.h>

#include "pcc_channels.h"
#include "pcc_plan_signature_t.h"
#include "pcc_plan_store.h"

static const char kDomain[] = "pcc-plan-signature-1";

void pcc_plan_knot_hash(const void *knot, int len, uint8_t out[PCC_PLAN_HASH_LEN]) {
  crypto_hash_sha256(out, (const uint8_t *)knot, len > 0 ? (unsigned long long)len : 0u);
}

static void signed_message(const uint8_t header_hash[PCC_PLAN_HASH_LEN],
                           const uint8_t head[PCC_PLAN_HASH_LEN],
                           uint8_t msg[sizeof kDomain + 2 * PCC_PLAN_HASH_LEN]) {
  memcpy(msg, kDomain, sizeof kDomain);
  memcpy(msg + sizeof kDomain, header_hash, PCC_PLAN_HASH_LEN);
  memcpy(msg + sizeof kDomain + PCC_PLAN_HASH_LEN, head, PCC_PLAN_HASH_LEN);
}

int pcc_plan_public_key(const uint8_t seed[PCC_KEY_LEN], uint8_t public_key[PCC_KEY_LEN]) {
  uint8_t sk[crypto_sign_SECRETKEYBYTES];
  if (seed == 0 || public_key == 0 || sodium_init() < 0) return -1;
  crypto_sign_seed_keypair(public_key, sk, seed);
  sodium_memzero(sk, sizeof sk);
  return 0;
}

int pcc_plan_sign(const uint8_t seed[PCC_KEY_LEN], const void *header, int header_len,
                  const uint8_t chain_head[PCC_PLAN_HASH_LEN], uint8_t public_key[PCC_KEY_LEN],
                  uint8_t signature[PCC_PLAN_SIG_LEN]) {
  if (seed == 0 || header == 0 || header_len < 1 || chain_head == 0 || public_key == 0 ||
      signature == 0 || sodium_init() < 0) {
    return -1;
  }
  uint8_t sk[crypto_sign_SECRETKEYBYTES], hh[PCC_PLAN_HASH_LEN];
  uint8_t msg[sizeof kDomain + 2 * PCC_PLAN_HASH_LEN];
  crypto_sign_seed_keypair(public_key, sk, seed);
  crypto_hash_sha256(hh, (const uint8_t *)header, (unsigned long long)header_len);
  signed_message(hh, chain_head, msg);
  crypto_sign_detached(signature, 0, msg, sizeof msg, sk);
  sodium_memzero(sk, sizeof sk);
  return 0;
}

int pcc_plan_verify_init(pcc_plan_verify_t *v, const uint8_t (*keys)[PCC_KEY_LEN], int n) {
  if (v == 0 || keys == 0 || n < 1 || n > PCC_PLAN_MAX_TRUSTED || sodium_init() < 0) return -1;
  memset(v, 0, sizeof *v);
  v->n_trusted = n;
  memcpy(v->trusted, keys, (size_t)n * PCC_KEY_LEN);
  return 0;
}

static int refuse(pcc_plan_verify_t *v, const char *why) {
  v->state = 3;
  snprintf(v->why, sizeof v->why, "%s", why);
  return PCC_VERIFY_ERR;
}

static int take_signature(pcc_plan_verify_t *v, const void *buf, int len) {
  pcc_plan_signature_t sig;
  if (pcc_plan_signature_t_decode(buf, 0, len, &sig) != len) {
    return refuse(v, "plan: the signature does not decode as pcc.plan_signature_t");
  }
  int trusted = -1;
  for (int i = 0; i < v->n_trusted; ++i) {
    if (sodium_memcmp(v->trusted[i], sig.public_key, PCC_KEY_LEN) == 0) trusted = i;
  }
  if (trusted < 0) return refuse(v, "plan: signed by a key that is not trusted (--trust-key)");
  uint8_t msg[sizeof kDomain + 2 * PCC_PLAN_HASH_LEN];
  signed_message(v->header_hash, sig.chain_head, msg);
  if (crypto_sign_verify_detached(sig.signature, msg, sizeof msg, sig.public_key) != 0) {
    return refuse(v, "plan: the signature does not verify (header or knots changed, or forged)");
  }
  memcpy(v->expect, sig.chain_head, PCC_PLAN_HASH_LEN);
  memcpy(v->signer, sig.public_key, PCC_KEY_LEN);
  v->state = 2;
  return PCC_VERIFY_TAKEN;
}

static int take_knot(pcc_plan_verify_t *v, const void *buf, int len) {
  const uint8_t *next = pcc_plan_knot_next(buf, len);
  if (next == 0) {
    char why[PCC_PLAN_SIGN_WHY_LEN];
    snprintf(why, sizeof why, "plan: knot %lld carries no chain hash (not from pcc-plan --sign)",
             (long long)v->knots);
    return refuse(v, why);
  }
  uint8_t h[PCC_PLAN_HASH_LEN];
  pcc_plan_knot_hash(buf, len, h);
  if (sodium_memcmp(h, v->expect, PCC_PLAN_HASH_LEN) != 0) {
    char why[PCC_PLAN_SIGN_WHY_LEN];
    snprintf(why, sizeof why, "plan: knot %lld is not the signed one (changed, reordered or forged)",
             (long long)v->knots);
    return refuse(v, why);
  }
  memcpy(v->expect, next, PCC_PLAN_HASH_LEN);
  v->knots++;
  return PCC_VERIFY_PASS;
}

int pcc_plan_verify_frame(pcc_plan_verify_t *v, const char *channel, const void *buf, int len) {
  static const uint8_t kEmpty = 0;
  if (v == 0 || channel == 0 || len < 0 || (buf == 0 && len != 0)) return PCC_VERIFY_ERR;
  if (buf == 0) buf = &kEmpty; /* an empty message, refused below for what it is */
  if (v->state == 3) return PCC_VERIFY_ERR;
  if (strcmp(channel, PCC_CH_PLAN_HEADER) == 0) {
    if (v->state != 0) return refuse(v, "plan: a second header");
    crypto_hash_sha256(v->header_hash, (const uint8_t *)buf, (unsigned long long)len);
    v->state = 1;
    return PCC_VERIFY_PASS;
  }
  if (strcmp(channel, PCC_CH_PLAN_SIGNATURE) == 0) {
    if (v->state != 1) return refuse(v, "plan: a signature not right after the header");
    return take_signature(v, buf, len);
  }
  if (strcmp(channel, PCC_CH_PLAN_KNOT) == 0) {
    if (v->state == 0) return PCC_VERIFY_TAKEN; /* a stream joined late: the store ignores it too */
    if (v->state == 1) return refuse(v, "plan: not signed (a trusted key is configured; sign with pcc-plan --sign)");
    return take_knot(v, buf, len);
  }
  return PCC_VERIFY_TAKEN;
}
