/* pcc-rt: plays a plan at a fixed step (docs/runtime.md). */
#define _GNU_SOURCE /* sched_setaffinity, CPU_SET */

#include <errno.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pcc_actuator.h"
#include "pcc_key_file.h"
#include "pcc_msg_auth.h"
#include "pcc_plan_file.h"
#include "pcc_plan_stream_lcm.h"
#include "pcc_rt_arm_file.h"
#include "pcc_rt_status_t.h"
#include "pcc_runtime.h"
#include "pcc_transport_can.h"
#include "pcc_transport_lcm.h"

static const char kUsage[] =
    "usage: pcc-rt (--plan PLAN.lcm | --plan-stream) --arm ARM.yaml [options]\n"
    "Plays a plan from pcc-plan at a fixed step: SNS correction on the model core, command limits,\n"
    "supervisor (INIT, RUN, HOLD, FAULT), commands and status over LCM or CAN.\n"
    "  --plan FILE        plan LCM log (pcc-plan ... --out FILE)\n"
    "  --plan-stream      receive the plan over LCM instead (PCC_PLAN_HEADER, a signed plan's\n"
    "                     PCC_PLAN_SIGNATURE, PCC_PLAN_KNOT, e.g. lcm-logplayer PLAN.lcm) and\n"
    "                     play it while it arrives, through a ring of\n"
    "                     --ring-kib KiB; HOLD (reason plan dry) when the ring runs dry\n"
    "  --stream-lead S    with --plan-stream: start, and resume after running dry, once the knots\n"
    "                     reach S s of plan time ahead (or the whole plan arrived); default 1\n"
    "  --ring-kib N       with --plan-stream: the ring's size, default 64\n"
    "  --plan-timeout S   with --plan-stream: give up (exit 2) when no header came within S s, or\n"
    "                     no further knot for S s while the plan waits for one; default 10\n"
    "  --turns N|forever  passes of a periodic plan (default the plan's own): N, or without end\n"
    "                     until SIGINT / SIGTERM, which stops at rest where a pass ends (the\n"
    "                     plan's ramp); a second signal stops at once\n"
    "  --arm FILE         the arm file, YAML: the arm and the runtime's settings (docs/arm_format.md)\n"
    "  --rate HZ          tick rate, default 1000; must match the tick the plan was made for\n"
    "  --ticks N          stop after N ticks (default: when the plan has been played)\n"
    "  --lcm-url URL      LCM provider, default the LCM default (LCM_DEFAULT_URL)\n"
    "  --loopback         no LCM for the plant: an in-memory perfect plant echoes every command as\n"
    "                     the state (a streamed plan still comes over --lcm-url)\n"
    "  --can IFACE        the plant on SocketCAN interface IFACE (e.g. vcan0) instead of LCM: commands\n"
    "                     and heartbeat out, joint state in, as docs/can.md; not with --plan-stream,\n"
    "                     --loopback or --lcm-url\n"
    "  --can-fd           with --can: CAN FD frames (one per direction and tick); default classic\n"
    "  --stale-ticks N    joint state older than N ticks leads to HOLD, default 20\n"
    "  --feedforward M    static (h(q): gravity as planned), dynamic (plus the planned motion's\n"
    "                     torques and the actuator lag; needs the arm file's runtime.dynamics) or\n"
    "                     none (no gravity compensation); default dynamic with runtime.dynamics\n"
    "  --min-compliance   command every VSA at its smallest compliance (for comparison)\n"
    "  --task-offset LIST offset of the position reference from the start, e.g. 0.005,0\n"
    "  --time-scale K     tick K times slower than real time (K dt of wall time per tick): the\n"
    "                     commands of the real rate on a slow host, e.g. an emulator; K < 1 plays\n"
    "                     faster than real time (a plant in memory, a stream played as fast)\n"
    "  --rt-priority N    run the tick loop at SCHED_FIFO priority N (1..99); default: as started\n"
    "  --cpu N            pin the process to CPU N\n"
    "  --late-us N        a wake-up later than N us counts as late (end line late_wakeups), default 100\n"
    "  --auth-key FILE    authenticate every LCM message (HMAC-SHA256, pcc-keygen hmac; mode 0600):\n"
    "                     sent ones sealed, received ones refused and counted unless their tag,\n"
    "                     sender sequence and time verify (docs/security.md); same key as pcc-sim\n"
    "  --auth-window S    with --auth-key: a message older or newer than S s is stale; default 2\n"
    "  --trust-key FILE   play only plans signed by this Ed25519 public key (pcc-keygen sign,\n"
    "                     pcc-plan --sign); repeat for up to 8 keys; a file or stream that is not\n"
    "                     signed by one of them is refused (exit 2)\n"
    "  --commands FILE    write every tick's state and actuator command (hexadecimal floats, one\n"
    "                     line a tick) to FILE: for comparing runs, not for real-time use\n"
    "  --check            validate plan and arm, then exit\n"
    "  --plan-samples F   write the plan as the runtime plays it, one CSV line a tick (tick, tau, s, t,\n"
    "                     q, q_dot, q_ddot, x, x_dot and phi = h(q)), then exit; with --turns\n"
    "  --help             this text\n"
    "Channels: in PCC_JOINT_STATE, PCC_TASK_OFFSET (and PCC_PLAN_HEADER, PCC_PLAN_SIGNATURE,\n"
    "PCC_PLAN_KNOT with --plan-stream); out PCC_ACTUATOR_CMD, PCC_RT_STATUS.\n"
    "With --auth-key an end line counts what authentication took and refused, by reason.\n"
    "With --can a second end line counts the bus: frames, drops, errors and every receiver fault.\n"
    "Exit status: 0 done, 1 ended in FAULT or a transport error (or no CAN interface), 2 bad input\n"
    "(one line on stderr).\n";

enum { POOL_DOUBLES = 2 * 1024 * 1024, HIST_US = 10000, STREAM_FRAMES_PER_TICK = 64 };
/* parse_args: go on and run (any other value is the exit status) */
enum { RUN = -1 };

_Static_assert(PCC_SUP_INIT == PCC_RT_STATUS_T_STATE_INIT && PCC_SUP_RUN == PCC_RT_STATUS_T_STATE_RUN &&
                   PCC_SUP_HOLD == PCC_RT_STATUS_T_STATE_HOLD && PCC_SUP_FAULT == PCC_RT_STATUS_T_STATE_FAULT,
               "supervisor states differ from pcc.rt_status_t STATE_*");

/* The command line. */
typedef struct {
  const char *plan_path, *arm_path, *url, *can_iface, *commands_path, *samples_path, *auth_key_path;
  const char *trust_paths[PCC_PLAN_MAX_TRUSTED];
  int n_trust;
  double auth_window;
  double rate, plan_timeout, time_scale, stream_lead;
  long ticks, stale, ring_kib, rt_priority, cpu, late_limit_us;
  int64_t turns; /* 0: the plan's own */
  int loopback, check_only, plan_stream, plan_timeout_given, stream_opts_given;
  int min_compliance, ff_given, n_offset, can_fd;
  pcc_tick_ff_t ff;
  double offset[PCC_MAX_TASK_P];
} options_t;

/* What the tick loop measured. */
typedef struct {
  int64_t ticks, late_max_ns, compute_sum_ns, late_wakeups, late_limit_ns;
  int64_t minor_faults, major_faults; /* page faults while ticking */
  double task_error_max;              /* over the ticks that played the plan */
  int64_t clamped_ticks;              /* ticks with an actuator on a position or rate limit */
  int state;
  int stream_failed;                  /* a streamed plan was refused or stalled */
} loop_stats_t;

static double g_pool[POOL_DOUBLES];
static FILE *g_commands; /* --commands */
static pcc_plan_store_t g_plan;
static pcc_plan_player_t g_player;
static pcc_plan_stream_t g_stream;
static pcc_plan_stream_lcm_t g_stream_lcm;
static int g_have_player;
static pcc_rt_config_t g_cfg;
static pcc_runtime_t g_rt;
static pcc_transport_lcm_t g_lcm;
static pcc_transport_loop_t g_loop;
static pcc_transport_can_t g_can;
static pcc_msg_auth_t g_auth;
static pcc_plan_verify_t g_verify;
static int64_t g_hist[HIST_US + 1];
static volatile sig_atomic_t g_stop; /* signals received */

static void on_signal(int sig) {
  (void)sig;
  g_stop++;
}

static int usage_error(const char *msg, const char *arg) {
  fprintf(stderr, "pcc-rt: %s%s%s\n", msg, arg ? " " : "", arg ? arg : "");
  return 2;
}

static int parse_long(const char *s, long lo, long hi, long *out) {
  char *end;
  errno = 0;
  const long v = strtol(s, &end, 10);
  if (errno || end == s || *end != '\0' || v < lo || v > hi) return 0;
  *out = v;
  return 1;
}

/* A whole-string number in [lo, hi]. */
static int parse_double(const char *s, double lo, double hi, double *out) {
  char *end;
  const double v = strtod(s, &end);
  if (end == s || *end != '\0' || !(v >= lo && v <= hi)) return 0;
  *out = v;
  return 1;
}

static int64_t now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static struct timespec to_ts(int64_t ns) {
  struct timespec ts = {(time_t)(ns / 1000000000), (long)(ns % 1000000000)};
  return ts;
}

static int64_t percentile_us(double p, int64_t total) {
  int64_t want = (int64_t)ceil(p * (double)total), seen = 0;
  for (int i = 0; i <= HIST_US; ++i) {
    seen += g_hist[i];
    if (seen >= want && want > 0) return i;
  }
  return HIST_US;
}

/* The supervisor state by the name of its pcc.rt_status_t STATE_* constant. */
static const char *state_name(int state) {
  switch (state) {
    case PCC_RT_STATUS_T_STATE_INIT: return "INIT";
    case PCC_RT_STATUS_T_STATE_RUN: return "RUN";
    case PCC_RT_STATUS_T_STATE_HOLD: return "HOLD";
    case PCC_RT_STATUS_T_STATE_FAULT: return "FAULT";
    default: return "?";
  }
}

/* --task-offset: at most PCC_MAX_TASK_P comma separated finite numbers. */
static int parse_offset(options_t *o, const char *arg) {
  const char *c = arg;
  int n;
  for (n = 0; n < PCC_MAX_TASK_P; ++n) {
    char *end;
    o->offset[n] = strtod(c, &end);
    if (end == c || !isfinite(o->offset[n]) || (*end != ',' && *end != '\0')) {
      return usage_error("--task-offset: comma separated finite numbers, got", arg);
    }
    c = end + 1;
    if (*end == '\0') break;
  }
  if (n == PCC_MAX_TASK_P) return usage_error("--task-offset: at most 3 entries, got", arg);
  o->n_offset = n + 1;
  return RUN;
}

/* An option that takes a value. */
static int takes_value(const char *a) {
  static const char *const names[] = {"--plan", "--arm", "--rate", "--ticks", "--lcm-url", "--stale-ticks",
                                      "--plan-timeout", "--feedforward", "--task-offset", "--can",
                                      "--time-scale", "--commands", "--turns", "--stream-lead", "--ring-kib", "--plan-samples",
                                      "--rt-priority", "--cpu", "--late-us", "--auth-key", "--auth-window",
                                      "--trust-key"};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
    if (strcmp(a, names[i]) == 0) return 1;
  }
  return 0;
}

/* An option without a value; 0 if a is none of them. */
static int parse_flag(options_t *o, const char *a) {
  if (strcmp(a, "--loopback") == 0) o->loopback = 1;
  else if (strcmp(a, "--check") == 0) o->check_only = 1;
  else if (strcmp(a, "--min-compliance") == 0) o->min_compliance = 1;
  else if (strcmp(a, "--plan-stream") == 0) o->plan_stream = 1;
  else if (strcmp(a, "--can-fd") == 0) o->can_fd = 1;
  else return 0;
  return 1;
}

/* A numeric option a with its value v; RUN, or the exit status of a bad value. */
static int parse_number(options_t *o, const char *a, const char *v) {
  if (strcmp(a, "--time-scale") == 0) {
    if (!parse_double(v, 0.01, 1000.0, &o->time_scale)) return usage_error("--time-scale: a factor in [0.01, 1000], got", v);
  } else if (strcmp(a, "--rate") == 0) {
    if (!parse_double(v, 1.0, 100000.0, &o->rate)) return usage_error("--rate: a number of Hz in [1, 100000], got", v);
  } else if (strcmp(a, "--plan-timeout") == 0) {
    if (!parse_double(v, 0.001, 86400.0, &o->plan_timeout)) {
      return usage_error("--plan-timeout: a number of seconds in [0.001, 86400], got", v);
    }
    o->plan_timeout_given = 1;
  } else if (strcmp(a, "--turns") == 0) {
    long n = 0;
    if (strcmp(v, "forever") == 0) {
      o->turns = PCC_TIME_LAW_FOREVER;
    } else if (parse_long(v, 1, 1000000000L, &n)) {
      o->turns = n;
    } else {
      return usage_error("--turns: a count >= 1 or forever, got", v);
    }
  } else if (strcmp(a, "--stream-lead") == 0) {
    if (!parse_double(v, 0.0, 3600.0, &o->stream_lead)) return usage_error("--stream-lead: seconds in [0, 3600], got", v);
    o->stream_opts_given = 1;
  } else if (strcmp(a, "--ring-kib") == 0) {
    if (!parse_long(v, 1, POOL_DOUBLES / 128, &o->ring_kib)) return usage_error("--ring-kib: KiB in [1, 16384], got", v);
    o->stream_opts_given = 1;
  } else if (strcmp(a, "--rt-priority") == 0) {
    if (!parse_long(v, 1, 99, &o->rt_priority)) return usage_error("--rt-priority: a SCHED_FIFO priority in [1, 99], got", v);
  } else if (strcmp(a, "--cpu") == 0) {
    if (!parse_long(v, 0, CPU_SETSIZE - 1, &o->cpu)) return usage_error("--cpu: a CPU number >= 0, got", v);
  } else if (strcmp(a, "--late-us") == 0) {
    if (!parse_long(v, 1, 1000000L, &o->late_limit_us)) return usage_error("--late-us: microseconds >= 1, got", v);
  } else if (strcmp(a, "--plan-samples") == 0) {
    o->samples_path = v;
  } else if (strcmp(a, "--commands") == 0) {
    o->commands_path = v;
  } else if (strcmp(a, "--ticks") == 0) {
    if (!parse_long(v, 0, 2000000000L, &o->ticks)) return usage_error("--ticks: a count >= 0, got", v);
  } else if (strcmp(a, "--stale-ticks") == 0) {
    if (!parse_long(v, 1, 1000000L, &o->stale)) return usage_error("--stale-ticks: a count >= 1, got", v);
  } else {
    return usage_error("unknown argument", a);
  }
  return RUN;
}

/* Option a (one of takes_value's) with its value v; RUN, or the exit status of a bad value. */
static int parse_value(options_t *o, const char *a, const char *v) {
  if (strcmp(a, "--plan") == 0) {
    o->plan_path = v;
  } else if (strcmp(a, "--arm") == 0) {
    o->arm_path = v;
  } else if (strcmp(a, "--lcm-url") == 0) {
    o->url = v;
  } else if (strcmp(a, "--can") == 0) {
    o->can_iface = v;
    if (*v == '\0') return usage_error("--can: an interface name, e.g. vcan0", 0);
  } else if (strcmp(a, "--feedforward") == 0) {
    if (pcc_rt_feedforward_parse(v, &o->ff) != PCC_RT_OK) {
      return usage_error("--feedforward: static, dynamic or none, got", v);
    }
    o->ff_given = 1;
  } else if (strcmp(a, "--task-offset") == 0) {
    return parse_offset(o, v);
  } else if (strcmp(a, "--auth-key") == 0) {
    o->auth_key_path = v;
  } else if (strcmp(a, "--auth-window") == 0) {
    if (!parse_double(v, 0.001, 3600.0, &o->auth_window)) return usage_error("--auth-window: seconds in [0.001, 3600], got", v);
  } else if (strcmp(a, "--trust-key") == 0) {
    if (o->n_trust == PCC_PLAN_MAX_TRUSTED) return usage_error("--trust-key: at most 8 keys", 0);
    o->trust_paths[o->n_trust++] = v;
  } else {
    return parse_number(o, a, v);
  }
  return RUN;
}

/* Options that exclude or need each other. */
static int check_options(const options_t *o) {
  if ((o->plan_path != 0) == o->plan_stream) {
    return usage_error("give exactly one of --plan FILE and --plan-stream (see --help)", 0);
  }
  if (o->plan_timeout_given && !o->plan_stream) return usage_error("--plan-timeout: only with --plan-stream", 0);
  if (o->samples_path && (o->plan_stream || (o->turns == PCC_TIME_LAW_FOREVER))) {
    return usage_error("--plan-samples: a plan file played a number of turns, not a stream or forever", 0);
  }
  if (o->stream_opts_given && !o->plan_stream) {
    return usage_error("--stream-lead, --ring-kib: only with --plan-stream", 0);
  }
  if (o->arm_path == 0) return usage_error("--arm FILE is required (see --help)", 0);
  if (o->can_fd && !o->can_iface) return usage_error("--can-fd: only with --can IFACE", 0);
  if (o->auth_key_path && o->loopback) return usage_error("--auth-key: not with --loopback (no messages to authenticate)", 0);
  if (o->auth_key_path && o->can_iface && !o->can_fd) {
    return usage_error("--auth-key: classic CAN frames have no room for a MAC; use --can-fd (docs/can.md)", 0);
  }
  if (o->can_iface && (o->plan_stream || o->loopback || o->url)) {
    return usage_error("--can: not with --plan-stream, --loopback or --lcm-url (the plant is on CAN)", 0);
  }
  return RUN;
}

/* The command line into o; RUN, or the exit status (0 after --help). */
static int parse_args(int argc, char **argv, options_t *o) {
  memset(o, 0, sizeof *o);
  o->rate = 1000.0;
  o->plan_timeout = 10.0;
  o->stream_lead = 1.0;
  o->ring_kib = 64;
  o->cpu = -1;
  o->late_limit_us = 100;
  o->time_scale = 1.0;
  o->auth_window = PCC_AUTH_WINDOW_US_DEFAULT * 1e-6;
  o->ticks = -1;
  o->stale = 20;
  o->ff = PCC_TICK_FF_STATIC;
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      fputs(kUsage, stdout);
      return 0;
    }
    if (parse_flag(o, a)) continue;
    if (!takes_value(a)) return usage_error("unknown argument", a);
    if (i + 1 >= argc) return usage_error("missing value after", a);
    const int rc = parse_value(o, a, argv[++i]);
    if (rc != RUN) return rc;
  }
  return check_options(o);
}

/* The arm file and the command line's overrides into g_cfg. */
static int configure(const options_t *o) {
  char why[256];
  if (pcc_rt_arm_file_load(o->arm_path, &g_cfg, why, (int)sizeof why) != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: %s\n", why);
    return 2;
  }
  if (o->ff_given) {
    if (o->ff == PCC_TICK_FF_DYNAMIC && !g_cfg.has_dynamics) {
      fprintf(stderr, "pcc-rt: %s: --feedforward dynamic needs a runtime.dynamics section\n", o->arm_path);
      return 2;
    }
    g_cfg.tick.feedforward = o->ff;
  }
  g_cfg.tick.min_compliance = o->min_compliance;
  if (o->n_offset && o->n_offset != g_cfg.tick.m_p) {
    fprintf(stderr, "pcc-rt: --task-offset: expected %d entries (the arm's position coordinates), got %d\n",
            g_cfg.tick.m_p, o->n_offset);
    return 2;
  }
  return RUN;
}

/* --auth-key and --trust-key into g_auth and g_verify; RUN, or 2 with one line. */
static int load_keys(const options_t *o) {
  char why[PCC_KEY_WHY_LEN];
  const int err = o->auth_key_path ? pcc_msg_auth_init_file(&g_auth, o->auth_key_path,
                                                             (int64_t)llround(o->auth_window * 1e6), why,
                                                             (int)sizeof why)
                                    : PCC_KEY_OK;
  if (err != PCC_KEY_OK) {
    fprintf(stderr, "pcc-rt: --auth-key: %s\n", why);
    return err == PCC_KEY_ERR_ARG ? 1 : 2; /* ARG: libsodium did not start */
  }
  if (o->n_trust > 0) {
    uint8_t keys[PCC_PLAN_MAX_TRUSTED][PCC_KEY_LEN];
    for (int i = 0; i < o->n_trust; ++i) {
      if (pcc_key_file_read(o->trust_paths[i], PCC_KEY_SIGN_PUBLIC, keys[i], why, (int)sizeof why) != PCC_KEY_OK) {
        fprintf(stderr, "pcc-rt: --trust-key: %s\n", why);
        return 2;
      }
    }
    if (pcc_plan_verify_init(&g_verify, (const uint8_t(*)[PCC_KEY_LEN])keys, o->n_trust) != 0) {
      fprintf(stderr, "pcc-rt: --trust-key: cannot start the verifier (libsodium)\n");
      return 1;
    }
  }
  return RUN;
}

/* The dynamic feedforward on a plan that starts moving: the arm at rest gets a jolt. */
static void warn_moving_start(const char *plan_name) {
  pcc_plan_point_t p0;
  double v = 0.0;
  if (pcc_plan_player_point(&g_player, 0, &p0) == PCC_RT_OK) {
    for (int i = 0; i < g_plan.n_q; ++i) v = fmax(v, fabs(p0.q_dot[i]));
  }
  if (v > 1e-9) {
    fprintf(stderr, "pcc-rt: warning: %s starts moving (|q_dot| %.3g /s) while the arm is at rest: the "
            "dynamic feedforward will jolt it; plan with --ramp, or use --feedforward static\n", plan_name, v);
  }
}

/* The player on the plan once its header came; PCC_RT_ERR_ARG for --turns on a plan that is not
 * periodic. */
static int start_player(const options_t *o) {
  if (g_have_player) return PCC_RT_OK;
  const int err = pcc_plan_player_init(&g_player, &g_plan, o->turns);
  if (err == PCC_RT_OK) g_have_player = 1;
  return err;
}

static const options_t *g_opts; /* for stream_ready */

/* A streamed plan may start: the header came, and the knots reach the lead or all arrived. */
static int stream_ready(void *user) {
  (void)user;
  if (!g_plan.have_header || start_player(g_opts) != PCC_RT_OK) return g_plan.have_header;
  const int64_t lead = (int64_t)llround(g_opts->stream_lead * 1e6 / (double)g_plan.dt_us);
  /* --check: every knot and the CRC over them, not only the start */
  if (g_opts->check_only) return g_plan.complete;
  return g_plan.complete || pcc_plan_player_covers(&g_player, lead > 1 ? lead : 1);
}

/* The plan from the file, or the start of the stream, into g_plan, and the player on it. */
static int load_plan(const options_t *o, int64_t dt_us, const char *plan_name) {
  /* a streamed plan's ring, else the whole pool; a refused init is reported, with its reason,
   * by the load that follows */
  const size_t pool = o->plan_stream ? (size_t)o->ring_kib * 1024u / sizeof(double) : POOL_DOUBLES;
  (void)pcc_plan_store_init(&g_plan, &g_cfg.arm, g_cfg.name, g_cfg.tick.m_p, dt_us, g_pool, pool);
  if (o->plan_stream) {
    g_opts = o;
    (void)pcc_plan_stream_init(&g_stream, &g_plan); /* both are static: never refused */
    if (pcc_plan_stream_lcm_open(&g_stream_lcm, &g_stream, o->n_trust > 0 ? &g_verify : 0, o->url) != PCC_RT_OK) {
      fprintf(stderr, "pcc-rt: %s\n", g_stream_lcm.why);
      return 1;
    }
    const int err = pcc_plan_stream_lcm_wait(&g_stream_lcm, stream_ready, 0, (int64_t)llround(o->plan_timeout * 1000.0));
    if (err != PCC_RT_OK) {
      fprintf(stderr, "pcc-rt: %s\n", err == PCC_RT_ERR_IO ? g_stream_lcm.why : g_stream.why);
      return err == PCC_RT_ERR_IO ? 1 : 2;
    }
  } else if ((o->n_trust > 0 ? pcc_plan_file_load_verified(&g_plan, o->plan_path, &g_verify)
                              : pcc_plan_file_load(&g_plan, o->plan_path)) != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: %s: %s\n", o->plan_path, g_plan.why);
    return 2;
  }
  if (start_player(o) != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: --turns: %s holds a plan that is not periodic (it plays its %lld passes)\n", plan_name,
            (long long)g_plan.turns);
    return 2;
  }
  if (g_cfg.tick.feedforward == PCC_TICK_FF_DYNAMIC) warn_moving_start(plan_name);
  return RUN;
}

/* --plan-samples: every tick of the plan as the player gives it, CSV (complete, or none). */
static int write_samples(const char *path) {
  FILE *f = fopen(path, "w");
  if (f == 0) {
    fprintf(stderr, "pcc-rt: --plan-samples: cannot create %s\n", path);
    return 2;
  }
  const int n = g_plan.n_q, m = g_plan.m_x, n_p = n / 2;
  static const char *const groups[] = {"q", "qd", "qdd"};
  fputs("tick,tau,s,t", f);
  for (int g = 0; g < 3; ++g) {
    for (int i = 0; i < n; ++i) fprintf(f, ",%s_%c%d", groups[g], i < n_p ? 'p' : 'c', i % n_p + 1);
  }
  for (int i = 0; i < m; ++i) fprintf(f, ",x_%d", i + 1);
  for (int i = 0; i < m; ++i) fprintf(f, ",xd_%d", i + 1);
  for (int i = 0; i < n; ++i) fprintf(f, ",phi_%c%d", i < n_p ? 'p' : 'c', i % n_p + 1);
  fputc('\n', f);
  int err = PCC_RT_OK;
  for (int64_t k = 0; k <= g_player.last && err == PCC_RT_OK; ++k) {
    pcc_plan_point_t p;
    double phi[PCC_MAX_Q];
    err = pcc_plan_player_point(&g_player, k, &p);
    if (err == PCC_RT_OK && pcc_actuator_map(&g_cfg.arm, p.q, phi) != PCC_OK) err = PCC_RT_ERR_CORE;
    if (err != PCC_RT_OK) break;
    fprintf(f, "%lld,%.17g,%.17g,%.17g", (long long)k, p.tau, p.s, p.t);
    const double *vals[] = {p.q, p.q_dot, p.q_ddot};
    for (int g = 0; g < 3; ++g) {
      for (int i = 0; i < n; ++i) fprintf(f, ",%.17g", vals[g][i]);
    }
    for (int i = 0; i < m; ++i) fprintf(f, ",%.17g", p.x[i]);
    for (int i = 0; i < m; ++i) fprintf(f, ",%.17g", p.x_dot[i]);
    for (int i = 0; i < n; ++i) fprintf(f, ",%.17g", phi[i]);
    fputc('\n', f);
  }
  if (fclose(f) != 0 || err != PCC_RT_OK) {
    remove(path);
    fprintf(stderr, "pcc-rt: --plan-samples: %s\n", err != PCC_RT_OK ? pcc_rt_strerror(err) : "write failed");
    return err != PCC_RT_OK ? 2 : 1;
  }
  return 0;
}

/* The plant's transport: loopback, CAN or LCM. */
static const pcc_transport_ops_t *transport(const options_t *o, void **ctx) {
  if (o->loopback) {
    g_loop.echo = 1;
    *ctx = &g_loop;
    return &pcc_transport_loop_ops;
  }
  if (o->can_iface) {
    *ctx = &g_can;
    return &pcc_transport_can_ops;
  }
  if (o->auth_key_path) g_lcm.auth = &g_auth;
  *ctx = &g_lcm;
  return &pcc_transport_lcm_ops;
}

/* The runtime on the loaded plan, with its supervisor, transport and any task offset. */
static int init_runtime(const options_t *o, int64_t dt_us, const char *plan_name, const pcc_transport_ops_t **ops,
                        void **ctx) {
  pcc_sup_cfg_t sup;
  pcc_sup_cfg_default(&sup);
  sup.stale_ticks = (int)o->stale;
  *ops = transport(o, ctx);
  if (o->can_iface &&
      pcc_transport_can_init(&g_can, &g_cfg.arm, o->can_fd ? PCC_CAN_FD : PCC_CAN_CLASSIC, dt_us) != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: %s: the arm's %d joints do not fit the CAN protocol\n", o->arm_path, g_cfg.arm.n_joints);
    return 2;
  }
  if (o->can_iface && o->auth_key_path && pcc_transport_can_set_key(&g_can, g_auth.key) != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: --auth-key: %s\n", g_can.key_error ? g_can.key_error : "refused by the CAN transport");
    return 2;
  }
  const int err = pcc_runtime_init(&g_rt, &g_player, &g_cfg.tick, &sup, *ops, *ctx);
  if (err != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: %s: the plan's first configuration is not admissible for the arm (%s)\n", plan_name,
            pcc_rt_strerror(err));
    return 2;
  }
  if (pcc_runtime_set_limits(&g_rt, &g_cfg.limits) != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: %s: runtime.input_limits: every bound must be > 0\n", o->arm_path);
    return 2;
  }
  if (o->auth_key_path) g_rt.auth_refused = o->can_iface ? &g_can.stats.auth_refused : &g_auth.refused_total;
  if (o->n_offset) {
    /* as if a pcc.task_offset_t had arrived before the first tick (within the same bound); a
     * later one replaces it */
    if (!pcc_input_limits_offset_ok(&g_cfg.limits, o->n_offset, o->n_offset, o->offset, o->offset, o->offset, 1)) {
      fprintf(stderr, "pcc-rt: --task-offset: larger than runtime.input_limits.offset_position %.6g\n",
              g_cfg.limits.offset_position);
      return 2;
    }
    g_rt.have_offset = 1;
    for (int i = 0; i < o->n_offset; ++i) g_rt.offset[i] = o->offset[i];
  }
  if (o->plan_stream) g_rt.lead_ticks = (int64_t)llround(o->stream_lead * 1e6 / (double)dt_us);
  return RUN;
}

/* What real-time deployments expect of the process: memory locked (no page faults from paging
 * in the loop), the stack prefaulted, optionally SCHED_FIFO and a CPU of its own. A refused lock
 * or priority is reported and the run goes on (an unprivileged host); the counters in the end
 * line show what it cost. */
static int realtime_setup(const options_t *o) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    fprintf(stderr, "pcc-rt: warning: memory not locked (%s): page faults may reach the loop\n", strerror(errno));
  }
  volatile unsigned char stack[256 * 1024];
  for (size_t i = 0; i < sizeof stack; i += 4096) stack[i] = 0;
  if (o->cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET((int)o->cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) {
      fprintf(stderr, "pcc-rt: --cpu %ld: %s\n", o->cpu, strerror(errno));
      return 1;
    }
  }
  if (o->rt_priority > 0) {
    struct sched_param sp = {.sched_priority = (int)o->rt_priority};
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
      fprintf(stderr, "pcc-rt: --rt-priority %ld: %s\n", o->rt_priority, strerror(errno));
      return 1;
    }
  }
  return RUN;
}

/* Opens the transport and gets ready to tick: signals stop the loop, a loopback plant starts
 * where the plan starts. */
static int start_realtime(const options_t *o, int64_t dt_us, const pcc_transport_ops_t *ops, void *ctx) {
  if (o->can_iface && ops->open(ctx, o->can_iface) != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: cannot open CAN interface %s: %s\n", o->can_iface, strerror(g_can.open_errno));
    return 1;
  }
  if (!o->can_iface && ops->open(ctx, o->url) != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: %s: cannot open transport\n", o->url ? o->url : "(LCM default)");
    return 1;
  }
  if (o->loopback) (void)pcc_runtime_process(&g_rt, dt_us); /* a failure shows in the first tick's state */
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  return RUN;
}

/* One tick at the deadline *next; its compute time and lateness go to the status and s. */
static void timed_tick(int64_t *next, int64_t period_ns, int64_t dt_us, loop_stats_t *s) {
  *next += period_ns;
  const struct timespec ts = to_ts(*next);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, 0) == EINTR && !g_stop) {
  }
  const int64_t wake = now_ns();
  const int64_t late = wake - *next;
  (void)pcc_plan_stream_lcm_poll(&g_stream_lcm, STREAM_FRAMES_PER_TICK);
  const int64_t played = g_rt.plan_index;
  s->state = pcc_runtime_process(&g_rt, dt_us);
  if (g_rt.plan_index != played && g_rt.tick.task_error > s->task_error_max) s->task_error_max = g_rt.tick.task_error;
  if (g_rt.tick.clamped != 0) s->clamped_ticks++;
  if (late > s->late_limit_ns) s->late_wakeups++;
  const int64_t done = now_ns();
  const int64_t compute = done - wake;
  pcc_runtime_timing(&g_rt, (int32_t)(compute / 1000), (int32_t)(late / 1000), done > *next + period_ns);
  s->compute_sum_ns += compute;
  if (late > s->late_max_ns) s->late_max_ns = late;
  const int64_t us = compute / 1000;
  g_hist[us < HIST_US ? us : HIST_US]++;
  s->ticks++;
  if (done - *next > 10 * period_ns) *next = done; /* far behind: skip, do not burst */
}

/* A streamed plan that stalled: a refused knot, or nothing new for --plan-timeout while the
 * runtime waits for it. Returns 1 (and says why) when the loop must end. */
static int stream_stalled(const options_t *o, int64_t *seen, int64_t *since_ns) {
  if (!o->plan_stream || g_stream.state == PCC_STREAM_COMPLETE) return 0;
  if (g_stream.state == PCC_STREAM_FAILED) {
    fprintf(stderr, "pcc-rt: %s\n", g_stream.why);
    return 1;
  }
  const int64_t now = now_ns();
  if (g_stream.progress != *seen || !g_rt.dry) {
    *seen = g_stream.progress;
    *since_ns = now;
    return 0;
  }
  if (now - *since_ns < (int64_t)llround(o->plan_timeout * 1e9)) return 0;
  (void)pcc_plan_stream_timeout(&g_stream, (int64_t)llround(o->plan_timeout * 1000.0));
  fprintf(stderr, "pcc-rt: %s\n", g_stream.why);
  return 1;
}

/* Ticks until --ticks, the plan's end, FAULT, an error, a stalled stream or a signal (a periodic
 * plan: the first signal stops it at rest where a pass ends). */
static loop_stats_t run_loop(const options_t *o, int64_t dt_us) {
  /* --time-scale K: the same ticks, K times slower on the wall clock */
  const int64_t period_ns = (int64_t)llround((double)dt_us * 1000.0 * o->time_scale);
  loop_stats_t s;
  memset(&s, 0, sizeof s);
  s.state = PCC_SUP_INIT;
  s.late_limit_ns = o->late_limit_us * 1000;
  struct rusage ru0, ru1;
  getrusage(RUSAGE_SELF, &ru0);
  int64_t next = now_ns(), seen = g_stream.progress, since = next;
  int stopping = 0;
  while ((o->ticks < 0 || s.ticks < o->ticks)) {
    if (g_stop && (!g_plan.periodic || g_stop > 1 || g_rt.sup.state != PCC_SUP_RUN)) break;
    if (g_stop && !stopping) {
      stopping = 1;
      const int64_t last = pcc_plan_player_stop(&g_player, g_rt.plan_index);
      fprintf(stderr, "pcc-rt: stopping: at rest in %.3f s, after %lld passes\n",
              (double)(last - g_rt.plan_index) * (double)dt_us * 1e-6, (long long)g_player.law.turns);
    }
    timed_tick(&next, period_ns, dt_us, &s);
    if (g_commands) {
      fprintf(g_commands, "%lld %d", (long long)g_rt.tick_count, s.state);
      for (int i = 0; i < g_rt.tick.n; ++i) fprintf(g_commands, " %a", g_rt.tick.phi_cmd[i]);
      fputc('\n', g_commands);
    }
    if (s.state < 0 || s.state == PCC_SUP_FAULT) break;
    if (stream_stalled(o, &seen, &since)) {
      s.stream_failed = 1;
      break;
    }
    if (o->ticks < 0 && g_rt.plan_index >= g_player.last) break;
  }
  getrusage(RUSAGE_SELF, &ru1);
  s.minor_faults = ru1.ru_minflt - ru0.ru_minflt;
  s.major_faults = ru1.ru_majflt - ru0.ru_majflt;
  return s;
}

/* The CAN link's and receiver's counters, one line. */
static void report_can(const char *iface) {
  const pcc_can_link_stats_t *c = &g_can.stats;
  const pcc_can_rx_stats_t *r = &g_can.rx.stats;
  printf("pcc-rt: can %s frames_tx %lld frames_rx %lld heartbeats_tx %lld states %lld tx_drop %lld "
         "tx_err %lld rx_err %lld encode_err %lld err_frames %lld bus_off %lld err_passive %lld "
         "restarted %lld other_frames %lld hold_polls %lld accepted %lld ignored %lld unknown_id %lld "
         "bad_dlc %lld bad_crc %lld repeated %lld reordered %lld lost %lld mixed %lld incomplete %lld "
         "resync %lld hb_timeout %lld peer_fault %lld emcy %lld hold %lld auth_refused %lld auth_mac %lld "
         "auth_fresh %lld\n",
         iface, (long long)c->frames_tx, (long long)c->frames_rx, (long long)c->heartbeats_tx,
         (long long)c->states, (long long)c->tx_drop, (long long)c->tx_err, (long long)c->rx_err,
         (long long)c->encode_err, (long long)c->err_frames, (long long)c->bus_off,
         (long long)c->err_passive, (long long)c->restarted, (long long)c->other_frames,
         (long long)c->hold_polls, (long long)r->accepted, (long long)r->ignored,
         (long long)r->unknown_id, (long long)r->bad_dlc, (long long)r->bad_crc, (long long)r->repeated,
         (long long)r->reordered, (long long)r->lost, (long long)r->mixed, (long long)r->incomplete,
         (long long)r->resync, (long long)r->hb_timeout, (long long)r->peer_fault, (long long)r->emcy,
         (long long)r->hold, (long long)c->auth_refused, (long long)r->auth_mac, (long long)r->auth_fresh);
}

/* The end line: ticks, state, plan index, task error, compute time, lateness, counters. */
static void report(const loop_stats_t *s) {
  const int64_t n = s->ticks;
  printf("pcc-rt: ticks %lld state %s plan_index %lld plan_s %.6f task_error %.3g task_error_max %.3g compute_us mean "
         "%.1f p99 %lld max %d late_us max %lld late_wakeups %lld deadline_misses %lld page_faults minor %lld major %lld "
         "clamped_ticks %lld bad_frames %lld dry_ticks %lld offsets_refused %lld states_refused %lld "
         "auth_refused %lld core_err %d\n",
         (long long)n, state_name(s->state), (long long)g_rt.plan_index, g_rt.cur.s, g_rt.tick.task_error,
         s->task_error_max,
         n ? (double)s->compute_sum_ns / (double)n / 1000.0 : 0.0, (long long)percentile_us(0.99, n),
         g_rt.compute_max_us, (long long)(s->late_max_ns / 1000), (long long)s->late_wakeups,
         (long long)g_rt.deadline_misses, (long long)s->minor_faults, (long long)s->major_faults,
         (long long)s->clamped_ticks, (long long)g_rt.bad_frames, (long long)g_rt.dry_ticks,
         (long long)g_rt.offsets_refused, (long long)g_rt.states_refused,
         (long long)(g_rt.auth_refused ? *g_rt.auth_refused : 0), g_rt.tick.core_err);
}

/* With --auth-key on LCM: what authentication took and refused, by reason. */
static void report_auth(void) {
  char counts[256];
  printf("pcc-rt: auth %s\n", pcc_msg_auth_counts(&g_auth, counts, (int)sizeof counts));
}

int main(int argc, char **argv) {
  options_t o;
  int rc = parse_args(argc, argv, &o);
  if (rc == RUN) rc = configure(&o);
  if (rc == RUN) rc = load_keys(&o);
  const int64_t dt_us = (int64_t)llround(1e6 / o.rate);
  const char *plan_name = o.plan_stream ? "streamed plan" : o.plan_path;
  if (rc == RUN) rc = load_plan(&o, dt_us, plan_name);
  const pcc_transport_ops_t *ops = 0;
  void *ctx = 0;
  if (rc == RUN) rc = init_runtime(&o, dt_us, plan_name, &ops, &ctx);
  if (rc == RUN && o.samples_path) return write_samples(o.samples_path);
  if (rc == RUN && o.check_only) {
    char passes[48], ticks[48];
    if (g_player.law.turns == PCC_TIME_LAW_FOREVER) {
      snprintf(passes, sizeof passes, "passes without end");
      snprintf(ticks, sizeof ticks, "until stopped");
    } else {
      snprintf(passes, sizeof passes, "%lld passes", (long long)g_player.law.turns);
      snprintf(ticks, sizeof ticks, "%lld ticks", (long long)(g_player.last + 1));
    }
    char signer[48];
    signer[0] = '\0';
    if (o.n_trust > 0) {
      int k = snprintf(signer, sizeof signer, ", signed by ");
      for (int i = 0; i < 8; ++i) k += snprintf(signer + k, sizeof signer - (size_t)k, "%02x", g_verify.signer[i]);
    }
    printf("pcc-rt: %s%s ok: %lld knots, %s%s of %.6g s, ramps %.6g s, %s at %lld us, arm '%s'%s\n",
           o.plan_stream ? "" : "plan ", plan_name, (long long)g_plan.knot_count, g_plan.periodic ? "periodic, " : "",
           passes, g_plan.pass_s, g_plan.ramp_s, ticks, (long long)dt_us, g_cfg.name, signer);
    return 0;
  }
  if (rc == RUN && o.commands_path != 0) {
    g_commands = fopen(o.commands_path, "w");
    if (g_commands == 0) {
      fprintf(stderr, "pcc-rt: --commands: cannot create %s\n", o.commands_path);
      rc = 2;
    }
  }
  if (rc == RUN) rc = realtime_setup(&o);
  if (rc == RUN) rc = start_realtime(&o, dt_us, ops, ctx);
  if (rc != RUN) return rc;
  const loop_stats_t s = run_loop(&o, dt_us);
  ops->close(ctx);
  pcc_plan_stream_lcm_close(&g_stream_lcm);
  if (g_commands && fclose(g_commands) != 0) {
    fprintf(stderr, "pcc-rt: --commands: cannot write %s\n", o.commands_path);
    return 1;
  }
  report(&s);
  if (o.can_iface) report_can(o.can_iface);
  if (o.auth_key_path && !o.can_iface) report_auth();
  if (s.stream_failed) return 2;
  return s.state == PCC_SUP_FAULT || s.state < 0 ? 1 : 0;
}
