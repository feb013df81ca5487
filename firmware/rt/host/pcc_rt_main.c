/* pcc-rt: plays a plan at a fixed step (docs/runtime.md). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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
    "  --plan-stream      receive the plan over LCM instead (PCC_PLAN_HEADER, PCC_PLAN_SAMPLE, e.g.\n"
    "                     lcm-logplayer PLAN.lcm); ticks start once every sample and the CRC checked\n"
    "  --plan-timeout S   with --plan-stream: give up (exit 2) when no header came within S s, or\n"
    "                     no further sample for S s; default 10\n"
    "  --arm FILE         the arm file, YAML: the arm and the runtime's settings (docs/arm_format.md)\n"
    "  --rate HZ          tick rate, default 1000; must match the plan's sample period\n"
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
    "                     commands of the real rate on a slow host, e.g. an emulator\n"
    "  --commands FILE    write every tick's state and actuator command (hexadecimal floats, one\n"
    "                     line a tick) to FILE: for comparing runs, not for real-time use\n"
    "  --check            validate plan and arm, then exit\n"
    "  --help             this text\n"
    "Channels: in PCC_JOINT_STATE, PCC_TASK_OFFSET (and PCC_PLAN_HEADER, PCC_PLAN_SAMPLE before\n"
    "the ticks with --plan-stream); out PCC_ACTUATOR_CMD, PCC_RT_STATUS.\n"
    "With --can a second end line counts the bus: frames, drops, errors and every receiver fault.\n"
    "Exit status: 0 done, 1 ended in FAULT or a transport error (or no CAN interface), 2 bad input\n"
    "(one line on stderr).\n";

enum { POOL_DOUBLES = 2 * 1024 * 1024, HIST_US = 10000 };
/* parse_args: go on and run (any other value is the exit status) */
enum { RUN = -1 };

_Static_assert(PCC_SUP_INIT == PCC_RT_STATUS_T_STATE_INIT && PCC_SUP_RUN == PCC_RT_STATUS_T_STATE_RUN &&
                   PCC_SUP_HOLD == PCC_RT_STATUS_T_STATE_HOLD && PCC_SUP_FAULT == PCC_RT_STATUS_T_STATE_FAULT,
               "supervisor states differ from pcc.rt_status_t STATE_*");

/* The command line. */
typedef struct {
  const char *plan_path, *arm_path, *url, *can_iface, *commands_path;
  double rate, plan_timeout, time_scale;
  long ticks, stale;
  int loopback, check_only, plan_stream, plan_timeout_given;
  int min_compliance, ff_given, n_offset, can_fd;
  pcc_tick_ff_t ff;
  double offset[PCC_MAX_TASK_P];
} options_t;

/* What the tick loop measured. */
typedef struct {
  int64_t ticks, late_max_ns, compute_sum_ns;
  int state;
} loop_stats_t;

static double g_pool[POOL_DOUBLES];
static FILE *g_commands; /* --commands */
static pcc_plan_store_t g_plan;
static pcc_plan_stream_t g_stream;
static pcc_rt_config_t g_cfg;
static pcc_runtime_t g_rt;
static pcc_transport_lcm_t g_lcm;
static pcc_transport_loop_t g_loop;
static pcc_transport_can_t g_can;
static int64_t g_hist[HIST_US + 1];
static volatile sig_atomic_t g_stop;

static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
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
                                      "--time-scale", "--commands"};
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
    if (!parse_double(v, 1.0, 1000.0, &o->time_scale)) return usage_error("--time-scale: a factor in [1, 1000], got", v);
  } else if (strcmp(a, "--rate") == 0) {
    if (!parse_double(v, 1.0, 100000.0, &o->rate)) return usage_error("--rate: a number of Hz in [1, 100000], got", v);
  } else if (strcmp(a, "--plan-timeout") == 0) {
    if (!parse_double(v, 0.001, 86400.0, &o->plan_timeout)) {
      return usage_error("--plan-timeout: a number of seconds in [0.001, 86400], got", v);
    }
    o->plan_timeout_given = 1;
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
  if (o->arm_path == 0) return usage_error("--arm FILE is required (see --help)", 0);
  if (o->can_fd && !o->can_iface) return usage_error("--can-fd: only with --can IFACE", 0);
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
  o->time_scale = 1.0;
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

/* The dynamic feedforward on a plan that starts moving: the arm at rest gets a jolt. */
static void warn_moving_start(const char *plan_name) {
  pcc_plan_point_t p0;
  double v = 0.0;
  if (pcc_plan_store_get(&g_plan, 0, &p0) == PCC_RT_OK) {
    for (int i = 0; i < g_plan.n_q; ++i) v = fmax(v, fabs(p0.q_dot[i]));
  }
  if (v > 1e-9) {
    fprintf(stderr, "pcc-rt: warning: %s starts moving (|q_dot| %.3g /s) while the arm is at rest: the "
            "dynamic feedforward will jolt it; plan with --ramp, or use --feedforward static\n", plan_name, v);
  }
}

/* The plan from the file or the stream into g_plan. */
static int load_plan(const options_t *o, int64_t dt_us, const char *plan_name) {
  /* a refused init is reported, with its reason, by the load that follows */
  (void)pcc_plan_store_init(&g_plan, &g_cfg.arm, g_cfg.name, g_cfg.tick.m_p, dt_us, g_pool, POOL_DOUBLES);
  if (o->plan_stream) {
    /* load, then play: nothing is ticked out before the whole plan arrived and its CRC matched */
    (void)pcc_plan_stream_init(&g_stream, &g_plan); /* both are static: never refused */
    const int err = pcc_plan_stream_receive_lcm(&g_stream, o->url, (int64_t)llround(o->plan_timeout * 1000.0));
    if (err != PCC_RT_OK) {
      fprintf(stderr, "pcc-rt: %s\n", g_stream.why);
      return err == PCC_RT_ERR_IO ? 1 : 2;
    }
  } else if (pcc_plan_file_load(&g_plan, o->plan_path) != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: %s: %s\n", o->plan_path, g_plan.why);
    return 2;
  }
  if (g_cfg.tick.feedforward == PCC_TICK_FF_DYNAMIC) warn_moving_start(plan_name);
  return RUN;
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
  const int err = pcc_runtime_init(&g_rt, &g_plan, &g_cfg.tick, &sup, *ops, *ctx);
  if (err != PCC_RT_OK) {
    fprintf(stderr, "pcc-rt: %s: the plan's first configuration is not admissible for the arm (%s)\n", plan_name,
            pcc_rt_strerror(err));
    return 2;
  }
  if (o->n_offset) {
    /* as if a pcc.task_offset_t had arrived before the first tick; a later one replaces it */
    g_rt.have_offset = 1;
    for (int i = 0; i < o->n_offset; ++i) g_rt.offset[i] = o->offset[i];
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
  s->state = pcc_runtime_process(&g_rt, dt_us);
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

/* Ticks until --ticks, the plan's end, FAULT, an error or a signal. */
static loop_stats_t run_loop(const options_t *o, int64_t dt_us) {
  /* --time-scale K: the same ticks, K times slower on the wall clock */
  const int64_t period_ns = (int64_t)llround((double)dt_us * 1000.0 * o->time_scale);
  loop_stats_t s = {0, 0, 0, PCC_SUP_INIT};
  int64_t next = now_ns();
  while (!g_stop && (o->ticks < 0 || s.ticks < o->ticks)) {
    timed_tick(&next, period_ns, dt_us, &s);
    if (g_commands) {
      fprintf(g_commands, "%lld %d", (long long)g_rt.tick_count, s.state);
      for (int i = 0; i < g_rt.tick.n; ++i) fprintf(g_commands, " %a", g_rt.tick.phi_cmd[i]);
      fputc('\n', g_commands);
    }
    if (s.state < 0 || s.state == PCC_SUP_FAULT) break;
    if (o->ticks < 0 && g_rt.plan_index >= g_plan.sample_count - 1) break;
  }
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
         "resync %lld hb_timeout %lld peer_fault %lld emcy %lld hold %lld\n",
         iface, (long long)c->frames_tx, (long long)c->frames_rx, (long long)c->heartbeats_tx,
         (long long)c->states, (long long)c->tx_drop, (long long)c->tx_err, (long long)c->rx_err,
         (long long)c->encode_err, (long long)c->err_frames, (long long)c->bus_off,
         (long long)c->err_passive, (long long)c->restarted, (long long)c->other_frames,
         (long long)c->hold_polls, (long long)r->accepted, (long long)r->ignored,
         (long long)r->unknown_id, (long long)r->bad_dlc, (long long)r->bad_crc, (long long)r->repeated,
         (long long)r->reordered, (long long)r->lost, (long long)r->mixed, (long long)r->incomplete,
         (long long)r->resync, (long long)r->hb_timeout, (long long)r->peer_fault, (long long)r->emcy,
         (long long)r->hold);
}

/* The end line: ticks, state, plan index, task error, compute time, lateness, counters. */
static void report(const loop_stats_t *s) {
  const int64_t n = s->ticks;
  printf("pcc-rt: ticks %lld state %s plan_index %lld task_error %.3g compute_us mean %.1f p99 %lld "
         "max %d late_us max %lld deadline_misses %lld bad_frames %lld core_err %d\n",
         (long long)n, state_name(s->state), (long long)g_rt.plan_index, g_rt.tick.task_error,
         n ? (double)s->compute_sum_ns / (double)n / 1000.0 : 0.0, (long long)percentile_us(0.99, n),
         g_rt.compute_max_us, (long long)(s->late_max_ns / 1000), (long long)g_rt.deadline_misses,
         (long long)g_rt.bad_frames, g_rt.tick.core_err);
}

int main(int argc, char **argv) {
  options_t o;
  int rc = parse_args(argc, argv, &o);
  if (rc == RUN) rc = configure(&o);
  const int64_t dt_us = (int64_t)llround(1e6 / o.rate);
  const char *plan_name = o.plan_stream ? "streamed plan" : o.plan_path;
  if (rc == RUN) rc = load_plan(&o, dt_us, plan_name);
  const pcc_transport_ops_t *ops = 0;
  void *ctx = 0;
  if (rc == RUN) rc = init_runtime(&o, dt_us, plan_name, &ops, &ctx);
  if (rc == RUN && o.check_only) {
    printf("pcc-rt: %s%s ok: %lld samples at %lld us, arm '%s'\n", o.plan_stream ? "" : "plan ", plan_name,
           (long long)g_plan.sample_count, (long long)dt_us, g_cfg.name);
    return 0;
  }
  if (rc == RUN && o.commands_path != 0) {
    g_commands = fopen(o.commands_path, "w");
    if (g_commands == 0) {
      fprintf(stderr, "pcc-rt: --commands: cannot create %s\n", o.commands_path);
      rc = 2;
    }
  }
  if (rc == RUN) rc = start_realtime(&o, dt_us, ops, ctx);
  if (rc != RUN) return rc;
  const loop_stats_t s = run_loop(&o, dt_us);
  ops->close(ctx);
  if (g_commands && fclose(g_commands) != 0) {
    fprintf(stderr, "pcc-rt: --commands: cannot write %s\n", o.commands_path);
    return 1;
  }
  report(&s);
  if (o.can_iface) report_can(o.can_iface);
  return s.state == PCC_SUP_FAULT || s.state < 0 ? 1 : 0;
}
