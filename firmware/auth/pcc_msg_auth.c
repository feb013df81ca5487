#define _POSIX_C_SOURCE 200809L

#include "pcc_msg_auth.h"

#include <sodium.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static const uint8_t kMagic[4] = {'P', 'C', 'A', '1'};
static const char kDomain[] = "pcc-msg-auth-1";

int64_t pcc_msg_auth_now_us(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static void put_be(uint8_t *p, uint64_t v, int n) {
  for (int i = n - 1; i >= 0; --i) {
    p[i] = (uint8_t)(v & 0xffu);
    v >>= 8;
  }
}

static uint64_t get_be(const uint8_t *p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

/* tag over domain, channel, payload and the trailer's first 16 bytes */
static void compute_tag(const uint8_t *key, const char *channel, const uint8_t *payload, int len,
                        const uint8_t *head16, uint8_t tag[PCC_AUTH_TAG_LEN]) {
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, key, PCC_KEY_LEN);
  crypto_auth_hmacsha256_update(&st, (const uint8_t *)kDomain, sizeof kDomain);
  crypto_auth_hmacsha256_update(&st, (const uint8_t *)channel, strlen(channel) + 1);
  crypto_auth_hmacsha256_update(&st, payload, (unsigned long long)len);
  crypto_auth_hmacsha256_update(&st, head16, 16);
  crypto_auth_hmacsha256_final(&st, tag);
  sodium_memzero(&st, sizeof st);
}

int pcc_msg_auth_init(pcc_msg_auth_t *a, const uint8_t key[PCC_KEY_LEN], uint32_t sender, int64_t window_us) {
  if (a == 0 || key == 0 || window_us < 1 || sodium_init() < 0) return PCC_AUTH_ERR_ARG;
  memset(a, 0, sizeof *a);
  memcpy(a->key, key, PCC_KEY_LEN);
  while (sender == 0) sender = randombytes_random();
  a->sender = sender;
  a->window_us = window_us;
  return PCC_AUTH_OK;
}

int pcc_msg_auth_seal(pcc_msg_auth_t *a, const char *channel, const void *payload, int len,
                      int64_t now_us, uint8_t *out, int cap) {
  if (a == 0 || channel == 0 || payload == 0 || out == 0 || len < 0 || now_us < 0 ||
      cap < len || cap - len < PCC_AUTH_TRAILER_LEN) {
    return PCC_AUTH_ERR_ARG;
  }
  a->seq = (uint64_t)now_us > a->seq ? (uint64_t)now_us : a->seq + 1u;
  if (out != payload) memmove(out, payload, (size_t)len);
  uint8_t *t = out + len;
  memcpy(t, kMagic, 4);
  put_be(t + 4, a->sender, 4);
  put_be(t + 8, a->seq, 8);
  compute_tag(a->key, channel, out, len, t, t + 16);
  a->sealed++;
  return len + PCC_AUTH_TRAILER_LEN;
}

/* whether the magic occurs in b[0..len) */
static int has_magic(const uint8_t *b, int len) {
  for (int i = 0; i + 4 <= len; ++i) {
    if (memcmp(b + i, kMagic, 4) == 0) return 1;
  }
  return 0;
}

static int refuse(pcc_msg_auth_t *a, int err) {
  a->refused[-err]++;
  a->refused_total++;
  return err;
}

int pcc_msg_auth_open(pcc_msg_auth_t *a, const char *channel, const void *buf, int len, int64_t now_us) {
  if (a == 0 || channel == 0 || buf == 0 || len < 0) return a == 0 ? PCC_AUTH_ERR_ARG : refuse(a, PCC_AUTH_ERR_ARG);
  const uint8_t *b = (const uint8_t *)buf;
  if (len < PCC_AUTH_TRAILER_LEN) {
    /* a frame that ends in part of the magic was cut; anything else never had a trailer */
    return refuse(a, has_magic(b, len) ? PCC_AUTH_ERR_SHORT : PCC_AUTH_ERR_MISSING);
  }
  const int n = len - PCC_AUTH_TRAILER_LEN;
  const uint8_t *t = b + n;
  if (memcmp(t, kMagic, 4) != 0) {
    return refuse(a, has_magic(b, len) ? PCC_AUTH_ERR_SHORT : PCC_AUTH_ERR_MISSING);
  }
  uint8_t tag[PCC_AUTH_TAG_LEN];
  compute_tag(a->key, channel, b, n, t, tag);
  const int good = sodium_memcmp(tag, t + 16, PCC_AUTH_TAG_LEN) == 0;
  sodium_memzero(tag, sizeof tag);
  if (!good) return refuse(a, PCC_AUTH_ERR_TAG);
  const uint32_t sender = (uint32_t)get_be(t + 4, 4);
  const uint64_t seq = get_be(t + 8, 8);
  const uint64_t now = now_us > 0 ? (uint64_t)now_us : 0u, w = (uint64_t)a->window_us;
  if (now > a->now_max) a->now_max = now;
  const uint64_t latest = a->now_max;
  if (seq > now + w || seq + w < latest) return refuse(a, PCC_AUTH_ERR_STALE);
  int slot = -1;
  for (int i = 0; i < a->n_peers; ++i) {
    if (a->peers[i].id == sender) slot = i;
  }
  if (slot >= 0 && seq <= a->peers[slot].last_seq) return refuse(a, PCC_AUTH_ERR_REPLAY);
  if (slot < 0) {
    /* forget senders silent for a window: what they sent is stale now */
    int kept = 0;
    for (int i = 0; i < a->n_peers; ++i) {
      if (a->peers[i].last_seq + w >= latest) a->peers[kept++] = a->peers[i];
    }
    a->n_peers = kept;
    if (a->n_peers == PCC_AUTH_MAX_SENDERS) return refuse(a, PCC_AUTH_ERR_SENDERS);
    slot = a->n_peers++;
    a->peers[slot].id = sender;
  }
  a->peers[slot].last_seq = seq;
  a->taken++;
  return n;
}

int pcc_msg_auth_init_file(pcc_msg_auth_t *a, const char *path, int64_t window_us, char *why, int cap) {
  uint8_t key[PCC_KEY_LEN];
  int err = pcc_key_file_read(path, PCC_KEY_HMAC, key, why, cap);
  if (err == PCC_KEY_OK && pcc_msg_auth_init(a, key, 0, window_us) != PCC_AUTH_OK) {
    snprintf(why, (size_t)cap, "cannot start the MAC (libsodium)");
    err = PCC_KEY_ERR_ARG;
  }
  sodium_memzero(key, sizeof key);
  return err;
}

char *pcc_msg_auth_counts(const pcc_msg_auth_t *a, char *out, int cap) {
  const int64_t *r = a->refused;
  snprintf(out, (size_t)cap,
           "sealed %lld taken %lld refused %lld forged %lld replayed %lld stale %lld truncated %lld "
           "unauthenticated %lld senders %lld",
           (long long)a->sealed, (long long)a->taken, (long long)a->refused_total,
           (long long)r[-PCC_AUTH_ERR_TAG], (long long)r[-PCC_AUTH_ERR_REPLAY], (long long)r[-PCC_AUTH_ERR_STALE],
           (long long)r[-PCC_AUTH_ERR_SHORT], (long long)r[-PCC_AUTH_ERR_MISSING], (long long)r[-PCC_AUTH_ERR_SENDERS]);
  return out;
}

const char *pcc_msg_auth_strerror(int err) {
  switch (err) {
    case PCC_AUTH_OK: return "ok";
    case PCC_AUTH_ERR_ARG: return "bad argument";
    case PCC_AUTH_ERR_SHORT: return "truncated";
    case PCC_AUTH_ERR_MISSING: return "unauthenticated";
    case PCC_AUTH_ERR_TAG: return "forged";
    case PCC_AUTH_ERR_REPLAY: return "replayed";
    case PCC_AUTH_ERR_STALE: return "stale";
    case PCC_AUTH_ERR_SENDERS: return "too many senders";
    default: return "unknown";
  }
}
