/* The runtime tick allocates nothing: malloc, calloc, realloc and free are interposed (glibc
 * __libc_* underneath) and counted while pcc_runtime_process() plays the whole plan over the
 * loopback transport. Loading the plan (init) may allocate; the ticks may not. Nor may taking a
 * streamed plan's frames (pcc_plan_stream_frame; the LCM that delivers them does allocate).
 * usage: rt_noheap_test ARM.yaml PLAN.lcm */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>

#include <lcm/eventlog.h>

#include "pcc_plan_file.h"
#include "pcc_plan_stream.h"
#include "pcc_rt_arm_file.h"
#include "pcc_runtime.h"

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void __libc_free(void *);

static volatile int g_counting;
static volatile long g_calls;

void *malloc(size_t n) {
  if (g_counting) g_calls++;
  return __libc_malloc(n);
}
void *calloc(size_t a, size_t b) {
  if (g_counting) g_calls++;
  return __libc_calloc(a, b);
}
void *realloc(void *p, size_t n) {
  if (g_counting) g_calls++;
  return __libc_realloc(p, n);
}
void free(void *p) {
  if (g_counting && p) g_calls++;
  __libc_free(p);
}

static double g_pool[1 << 18];
static pcc_plan_store_t g_plan;
static pcc_plan_player_t g_player;
static pcc_rt_config_t g_cfg;
static pcc_runtime_t g_rt;
static pcc_transport_loop_t g_loop;
static double g_pool2[1 << 18];
static pcc_plan_store_t g_plan2;
static pcc_plan_stream_t g_stream;

/* The plan file's events handed to a plan stream one by one; heap calls counted only inside
 * pcc_plan_stream_frame. Returns the stream state. */
static int stream_plan(const char *path, long *frames) {
  pcc_plan_store_init(&g_plan2, &g_cfg.arm, g_cfg.name, g_cfg.tick.m_p, 1000, g_pool2,
                      sizeof g_pool2 / sizeof g_pool2[0]);
  pcc_plan_stream_init(&g_stream, &g_plan2);
  lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
  if (log == 0) return -1;
  lcm_eventlog_event_t *ev;
  int state = g_stream.state;
  *frames = 0;
  while ((ev = lcm_eventlog_read_next_event(log)) != 0) {
    g_counting = 1;
    state = pcc_plan_stream_frame(&g_stream, ev->channel, ev->data, ev->datalen);
    g_counting = 0;
    (*frames)++;
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return state;
}

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: rt_noheap_test ARM.yaml PLAN.lcm\n");
    return 2;
  }
  char why[256];
  if (pcc_rt_arm_file_load(argv[1], &g_cfg, why, (int)sizeof why) != PCC_RT_OK) {
    fprintf(stderr, "%s\n", why);
    return 1;
  }
  pcc_plan_store_init(&g_plan, &g_cfg.arm, g_cfg.name, g_cfg.tick.m_p, 1000, g_pool,
                      sizeof g_pool / sizeof g_pool[0]);
  if (pcc_plan_file_load(&g_plan, argv[2]) != PCC_RT_OK) {
    fprintf(stderr, "%s\n", g_plan.why);
    return 1;
  }
  pcc_sup_cfg_t sup;
  pcc_sup_cfg_default(&sup);
  g_loop.echo = 1;
  if (pcc_plan_player_init(&g_player, &g_plan, 0) != PCC_RT_OK ||
      pcc_runtime_init(&g_rt, &g_player, &g_cfg.tick, &sup, &pcc_transport_loop_ops, &g_loop) !=
      PCC_RT_OK) {
    fprintf(stderr, "runtime init failed\n");
    return 1;
  }
  /* the interposition works: a call while counting is seen */
  void *(*volatile alloc)(size_t) = malloc;
  g_counting = 1;
  free(alloc(16));
  g_counting = 0;
  if (g_calls != 2) {
    fprintf(stderr, "malloc interposition not active (%ld calls seen)\n", g_calls);
    return 1;
  }
  g_calls = 0;
  const int64_t ticks = g_player.last + 51;
  int state = 0;
  g_counting = 1;
  for (int64_t k = 0; k < ticks; ++k) state = pcc_runtime_process(&g_rt, 1000);
  g_counting = 0;
  printf("%lld ticks, final state %d, heap calls during the ticks: %ld\n", (long long)ticks,
         state, g_calls);
  const long tick_calls = g_calls;
  g_calls = 0;
  long frames = 0;
  const int stream = stream_plan(argv[2], &frames);
  printf("%ld plan stream frames, final stream state %d, heap calls taking them: %ld\n", frames,
         stream, g_calls);
  return tick_calls == 0 && state == PCC_SUP_RUN && g_calls == 0 && stream == PCC_STREAM_COMPLETE
             ? 0
             : 1;
}
