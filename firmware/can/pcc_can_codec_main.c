/* pcc-can-codec: the CAN codec from the command line, for tests against the DBC files and for
 * making or reading frames by hand. Frames are written and read in cansend / candump -L syntax:
 * 080#0123... (classic) and 080##1... (FD, the digit after ## being the flags: 1 = BRS).
 * --key-hex selects the authenticated FD layout (pcc_can_secoc.h) with HMAC-SHA256 by
 * libsodium: encode writes freshness --fv and the MAC, decode verifies against --fv-last. */
#include <sodium.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pcc_can_codec.h"
#include "pcc_can_load.h"
#include "pcc_can_secoc.h"

static const char *usage =
    "usage: pcc-can-codec encode cmd       [--mode classic|fd] --n N --tick T --phi LIST\n"
    "       pcc-can-codec encode state     [--mode M] --n N --seq S --q-p LIST --phi-p LIST --phi-c LIST\n"
    "       pcc-can-codec encode heartbeat --node N --nmt X --state S [--reason R] --counter C\n"
    "       pcc-can-codec encode emcy      --node N --code C [--joint J] [--reg R] [--info I] --counter C\n"
    "       pcc-can-codec decode           [--mode M] --n N FRAME...\n"
    "       pcc-can-codec load             [--mode M] --n N --rate HZ [--data-rate BPS]\n"
    "                                      [--hb-period S] [--emcy-interval S] [--auth 0|1]\n"
    "LIST: comma-separated values (rad); --phi is [phi_p; phi_c], 2 N values.\n"
    "Authenticated FD (--mode fd, N <= 6): encode cmd|state --key-hex K --fv V writes freshness\n"
    "V and the MAC (K: 64 hex digits, the 32-byte key); decode --key-hex K [--fv-last L] verifies\n"
    "(fv=, or error=mac / error=freshness), decode --auth 1 shows fv_low and mac unverified.\n"
    "Exit status: 0 ok, 1 a value or frame refused (error=NAME on stdout), 2 usage.\n";

typedef struct {
  pcc_can_cfg_t cfg;
  long long tick, seq, node, nmt, state, reason, counter, code, joint, reg, info;
  const char *phi, *q_p, *phi_p, *phi_c;
  double rate, data_rate, hb_period, emcy_interval;
  int frames_at; /* argv index of the first frame (decode) */
  int have_key;
  uint8_t key[PCC_CAN_SECOC_KEY_LEN];
  unsigned long long fv, fv_last;
} args_t;

static const char *err_name(int err) {
  switch (err) {
    case PCC_CAN_ERR_ARG: return "arg";
    case PCC_CAN_ERR_RANGE: return "range";
    case PCC_CAN_ERR_NONFINITE: return "nonfinite";
    case PCC_CAN_ERR_ID: return "id";
    case PCC_CAN_ERR_DLC: return "dlc";
    case PCC_CAN_ERR_CRC: return "crc";
    case PCC_CAN_ERR_REPEATED: return "repeated";
    case PCC_CAN_ERR_REORDERED: return "reordered";
    case PCC_CAN_ERR_MIXED: return "mixed";
    case PCC_CAN_ERR_MAC: return "mac";
    case PCC_CAN_ERR_FRESHNESS: return "freshness";
    default: return "unknown";
  }
}

static int bad_usage(const char *why) {
  fprintf(stderr, "pcc-can-codec: %s\n%s", why, usage);
  return 2;
}

/* Parses "a,b,c" into v; returns the count or -1. */
static int parse_list(const char *s, double *v, int max) {
  int n = 0;
  while (s != 0 && *s != '\0') {
    char *end = 0;
    const double x = strtod(s, &end);
    if (end == s || n == max) return -1;
    v[n++] = x;
    s = *end == ',' ? end + 1 : end;
    if (*end != ',' && *end != '\0') return -1;
  }
  return n;
}

static int parse_int(const char *s, long long *out) {
  char *end = 0;
  *out = strtoll(s, &end, 0);
  return end != s && *end == '\0';
}

static int parse_u64(const char *s, unsigned long long *out) {
  char *end = 0;
  if (*s == '-') return 0;
  *out = strtoull(s, &end, 0);
  return end != s && *end == '\0';
}

static int parse_key(const char *s, uint8_t *key) {
  if (strlen(s) != 2u * PCC_CAN_SECOC_KEY_LEN) return 0;
  for (int i = 0; i < PCC_CAN_SECOC_KEY_LEN; ++i) {
    const char byte[3] = {s[2 * i], s[2 * i + 1], '\0'};
    char *e = 0;
    key[i] = (uint8_t)strtoul(byte, &e, 16);
    if (*e != '\0' || byte[0] == '-' || byte[0] == '+' || byte[0] == ' ') return 0;
  }
  return 1;
}

/* pcc_can_mac_fn with the key of the command line. */
static void hmac(void *user, const uint8_t *msg, int len, uint8_t *out) {
  (void)crypto_auth_hmacsha256(out, msg, (unsigned long long)len, (const uint8_t *)user);
}

static int parse_real(const char *s, double *out) {
  char *end = 0;
  *out = strtod(s, &end);
  return end != s && *end == '\0';
}

static int parse_args(int argc, char **argv, int first, args_t *a) {
  a->cfg.mode = PCC_CAN_CLASSIC;
  a->cfg.n_p = 0;
  a->tick = a->seq = a->node = a->nmt = a->state = a->counter = a->code = -1;
  a->reason = a->joint = a->reg = a->info = 0;
  a->phi = a->q_p = a->phi_p = a->phi_c = 0;
  a->rate = 0.0;
  a->data_rate = 2e6;
  a->hb_period = 0.1;
  a->emcy_interval = 0.0;
  a->frames_at = argc;
  a->have_key = 0;
  a->fv = a->fv_last = 0;
  a->cfg.auth = 0;
  for (int i = first; i < argc; ++i) {
    const char *k = argv[i];
    if (strncmp(k, "--", 2) != 0) {
      a->frames_at = i;
      return 1;
    }
    if (i + 1 >= argc) return 0;
    const char *v = argv[++i];
    long long n = 0;
    if (strcmp(k, "--mode") == 0) {
      if (strcmp(v, "classic") == 0) {
        a->cfg.mode = PCC_CAN_CLASSIC;
      } else if (strcmp(v, "fd") == 0) {
        a->cfg.mode = PCC_CAN_FD;
      } else {
        return 0;
      }
    } else if (strcmp(k, "--key-hex") == 0) {
      if (!parse_key(v, a->key)) return 0;
      a->have_key = 1;
      a->cfg.auth = 1;
    } else if (strcmp(k, "--fv") == 0) {
      if (!parse_u64(v, &a->fv)) return 0;
    } else if (strcmp(k, "--fv-last") == 0) {
      if (!parse_u64(v, &a->fv_last)) return 0;
    } else if (strcmp(k, "--phi") == 0) {
      a->phi = v;
    } else if (strcmp(k, "--q-p") == 0) {
      a->q_p = v;
    } else if (strcmp(k, "--phi-p") == 0) {
      a->phi_p = v;
    } else if (strcmp(k, "--phi-c") == 0) {
      a->phi_c = v;
    } else if (strcmp(k, "--rate") == 0) {
      if (!parse_real(v, &a->rate)) return 0;
    } else if (strcmp(k, "--data-rate") == 0) {
      if (!parse_real(v, &a->data_rate)) return 0;
    } else if (strcmp(k, "--hb-period") == 0) {
      if (!parse_real(v, &a->hb_period)) return 0;
    } else if (strcmp(k, "--emcy-interval") == 0) {
      if (!parse_real(v, &a->emcy_interval)) return 0;
    } else if (!parse_int(v, &n)) {
      return 0;
    } else if (strcmp(k, "--n") == 0) {
      a->cfg.n_p = (int)n;
    } else if (strcmp(k, "--auth") == 0) {
      if (n != 0 && n != 1) return 0;
      a->cfg.auth = (int)n;
    } else if (strcmp(k, "--tick") == 0) {
      a->tick = n;
    } else if (strcmp(k, "--seq") == 0) {
      a->seq = n;
    } else if (strcmp(k, "--node") == 0) {
      a->node = n;
    } else if (strcmp(k, "--nmt") == 0) {
      a->nmt = n;
    } else if (strcmp(k, "--state") == 0) {
      a->state = n;
    } else if (strcmp(k, "--reason") == 0) {
      a->reason = n;
    } else if (strcmp(k, "--counter") == 0) {
      a->counter = n;
    } else if (strcmp(k, "--code") == 0) {
      a->code = n;
    } else if (strcmp(k, "--joint") == 0) {
      a->joint = n;
    } else if (strcmp(k, "--reg") == 0) {
      a->reg = n;
    } else if (strcmp(k, "--info") == 0) {
      a->info = n;
    } else {
      return 0;
    }
  }
  return 1;
}

static void print_frame(const pcc_can_frame_t *f) {
  const int fd = (f->flags & PCC_CAN_FLAG_FD) != 0;
  printf("%03X#", (unsigned)f->id);
  if (fd) printf("#%X", (unsigned)(f->flags & 0x03u));
  for (int i = 0; i < f->len; ++i) printf("%02X", f->data[i]);
  printf("\n");
}

static int parse_frame(const char *s, pcc_can_frame_t *f) {
  char *end = 0;
  const unsigned long id = strtoul(s, &end, 16);
  if (end == s || *end != '#' || id > 0x7FFu) return 0;
  f->id = (uint32_t)id;
  f->flags = 0;
  const char *p = end + 1;
  if (*p == '#') {
    const char flag[2] = {p[1], '\0'};
    if (p[1] == '\0') return 0;
    f->flags = (uint8_t)(PCC_CAN_FLAG_FD | (strtoul(flag, 0, 16) & 0x03u));
    p += 2;
  }
  const size_t hex = strlen(p);
  if (hex % 2 != 0 || hex / 2 > PCC_CAN_MAX_LEN) return 0;
  f->len = (uint8_t)(hex / 2);
  for (size_t i = 0; i < hex / 2; ++i) {
    const char byte[3] = {p[2 * i], p[2 * i + 1], '\0'};
    char *e = 0;
    f->data[i] = (uint8_t)strtoul(byte, &e, 16);
    if (*e != '\0') return 0;
  }
  return 1;
}

static int refused(int err) {
  printf("error=%s\n", err_name(err));
  return 1;
}

/* Freshness and MAC into the authenticated frames (with --key-hex), then every frame out. */
static int print_frames(const args_t *a, pcc_can_frame_t *f, int n) {
  if (n < 0) return refused(n);
  uint8_t key[PCC_CAN_SECOC_KEY_LEN];
  memcpy(key, a->key, sizeof key);
  const pcc_can_secoc_t sec = {hmac, key};
  for (int i = 0; i < n; ++i) {
    if (a->have_key && pcc_can_secoc_applies(&a->cfg, &f[i])) {
      const int err = pcc_can_secoc_protect(&sec, a->fv, &f[i]);
      if (err != PCC_CAN_OK) return refused(err);
    }
  }
  for (int i = 0; i < n; ++i) print_frame(&f[i]);
  return 0;
}

static int encode(const char *what, const args_t *a) {
  pcc_can_frame_t f[PCC_CAN_MAX_FRAMES];
  const int n = a->cfg.n_p;
  if (strcmp(what, "cmd") == 0) {
    pcc_can_cmd_t c = {a->tick, 2 * n, {0}};
    if (a->tick < 0 || parse_list(a->phi, c.phi, PCC_MAX_Q) != 2 * n) {
      return bad_usage("encode cmd needs --n, --tick and 2 N values in --phi");
    }
    if (a->cfg.auth && !a->have_key) return bad_usage("authenticated frames need --key-hex");
    return print_frames(a, f, pcc_can_encode_cmd(&a->cfg, &c, f));
  }
  if (strcmp(what, "state") == 0) {
    pcc_can_state_t s;
    memset(&s, 0, sizeof s);
    s.seq = a->seq;
    s.n_q = 2 * n;
    if (n < 1 || n > PCC_MAX_JOINTS || a->seq < 0 || parse_list(a->q_p, s.q, n) != n ||
        parse_list(a->phi_p, s.phi, n) != n || parse_list(a->phi_c, s.phi + n, n) != n) {
      return bad_usage("encode state needs --n, --seq and N values in --q-p, --phi-p, --phi-c");
    }
    if (a->cfg.auth && !a->have_key) return bad_usage("authenticated frames need --key-hex");
    return print_frames(a, f, pcc_can_encode_state(&a->cfg, &s, f));
  }
  if (a->node < 0 || a->counter < 0) return bad_usage("needs --node and --counter");
  if (strcmp(what, "heartbeat") == 0) {
    if (a->nmt < 0 || a->state < 0) return bad_usage("encode heartbeat needs --nmt and --state");
    const pcc_can_heartbeat_t hb = {(uint8_t)a->node, (uint8_t)a->nmt, (uint8_t)a->state,
                                    (uint8_t)a->reason};
    return print_frames(a, f, pcc_can_encode_heartbeat(&hb, (unsigned)a->counter, f));
  }
  if (strcmp(what, "emcy") == 0) {
    if (a->code < 0) return bad_usage("encode emcy needs --code");
    const pcc_can_emcy_t e = {(uint8_t)a->node, (uint8_t)a->joint, (uint16_t)a->code,
                              (uint8_t)a->reg, (uint16_t)a->info};
    return print_frames(a, f, pcc_can_encode_emcy(&e, (unsigned)a->counter, f));
  }
  return bad_usage("encode what?");
}

static void print_values(const char *name, const double *v, unsigned mask) {
  for (int j = 0; j < PCC_MAX_JOINTS; ++j) {
    if (mask & (1u << j)) printf(" %s%d=%.17g", name, j + 1, v[j]);
  }
}

static int decode(int argc, char **argv, const args_t *a) {
  if (pcc_can_cfg_check(&a->cfg) != PCC_CAN_OK) return bad_usage("decode needs --n");
  int status = 0;
  for (int i = a->frames_at; i < argc; ++i) {
    pcc_can_frame_t f;
    pcc_can_msg_t m;
    if (!parse_frame(argv[i], &f)) return bad_usage("a frame is ID#HEX or ID##FHEX");
    int err = pcc_can_decode(&a->cfg, &f, &m);
    uint64_t fv = 0;
    const int auth = err == PCC_CAN_OK && pcc_can_secoc_applies(&a->cfg, &f);
    if (auth && a->have_key) {
      /* as the receiver: after --fv-last, within the default window */
      uint8_t key[PCC_CAN_SECOC_KEY_LEN];
      memcpy(key, a->key, sizeof key);
      const pcc_can_secoc_t sec = {hmac, key};
      err = pcc_can_secoc_verify(&sec, a->fv_last, pcc_can_secoc_window_default(), &f, &fv);
    }
    if (err != PCC_CAN_OK) {
      status = refused(err);
      continue;
    }
    static const char *kinds[] = {"", "cmd", "state", "heartbeat", "emcy"};
    printf("kind=%s node=%u counter=%u part=%u", kinds[m.kind], m.node, m.counter, m.part);
    print_values("q_p", m.q_p, m.mask_q);
    print_values("phi_p", m.phi_p, m.mask_p);
    print_values("phi_c", m.phi_c, m.mask_c);
    if (m.kind == PCC_CAN_MSG_HEARTBEAT) {
      printf(" nmt=%u state=%u reason=%u", m.hb.nmt, m.hb.state, m.hb.reason);
    } else if (m.kind == PCC_CAN_MSG_EMCY) {
      printf(" joint=%u code=%u reg=%u info=%u", m.emcy.joint, m.emcy.code, m.emcy.reg,
             m.emcy.info);
    }
    if (auth) {
      printf(" fv_low=%lu mac=", (unsigned long)pcc_can_secoc_fv_low(&f));
      for (int b = f.len - PCC_CAN_SECOC_MAC_BYTES; b < f.len; ++b) printf("%02X", f.data[b]);
      if (a->have_key) printf(" fv=%llu", (unsigned long long)fv);
    }
    printf("\n");
  }
  return status;
}

static int load(const args_t *a) {
  pcc_can_bus_t bus;
  pcc_can_bus_default(&bus);
  bus.data_bps = a->data_rate;
  bus.hb_period_s = a->hb_period;
  bus.emcy_interval_s = a->emcy_interval;
  bus.auth = a->cfg.auth;
  pcc_can_load_t l;
  const int err = pcc_can_bus_load(a->cfg.n_p, a->rate, a->cfg.mode, &bus, &l);
  if (err != PCC_CAN_OK) return bad_usage("load needs --n 1..8 and --rate > 0");
  printf("cmd_frames=%d state_frames=%d nodes=%d tick_bits=%.6g frames_per_ms=%.6g "
         "bits_per_ms=%.6g load=%.6g frames8_per_ms=%.6g\n",
         l.cmd_frames, l.state_frames, l.nodes, l.tick_bits, l.frames_per_ms, l.bits_per_ms,
         l.load, l.frames8_per_ms);
  return 0;
}

int main(int argc, char **argv) {
  if (argc < 2) return bad_usage("no command");
  const char *cmd = argv[1];
  const int encoding = strcmp(cmd, "encode") == 0;
  if (encoding && argc < 3) return bad_usage("encode what?");
  args_t a;
  if (!parse_args(argc, argv, encoding ? 3 : 2, &a)) return bad_usage("bad option");
  if (a.have_key && sodium_init() < 0) return bad_usage("libsodium failed to initialise");
  if (encoding) return encode(argv[2], &a);
  if (strcmp(cmd, "decode") == 0) return decode(argc, argv, &a);
  if (strcmp(cmd, "load") == 0) return load(&a);
  return bad_usage("unknown command");
}
