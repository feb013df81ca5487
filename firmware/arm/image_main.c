/* Test image for the Cortex-M4F cross build: a static plan (the 3R-VSA arm of
 * arms/anthropomorphic_3r.yaml held at one configuration for 0.2 s) is encoded as the LCM
 * plan messages (a header and N_KNOTS knots), loaded into the plan store in a static pool, and
 * PCC_ARM_TICKS ticks of the supervisor, the plan player and the tick run on it. No heap, no
 * I/O, no clock: the result goes to a volatile so nothing is optimized away. pcc_reset is the
 * entry; the image is linked to be measured and to catch unresolved symbols, not flashed (no
 * vector table, no clock or FPU set-up). */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "pcc_compliance.h"
#include "pcc_crc32.h"
#include "pcc_plan_header_t.h"
#include "pcc_plan_knot_t.h"
#include "pcc_plan_player.h"
#include "pcc_plan_store.h"
#include "pcc_supervisor.h"
#include "pcc_tick.h"
#include "pcc_vsa.h"

#ifndef PCC_ARM_TICKS
#define PCC_ARM_TICKS 200
#endif

enum { N_JOINTS = 3, N_Q = 2 * N_JOINTS, M_P = 2, M_X = 5, N_KNOTS = 4, DT_US = 1000 };
enum { N_V = 3 * (N_Q + M_X), POOL_LEN = N_KNOTS * (1 + N_V) };

static const char k_arm_name[] = "anthropomorphic-3r";
static const double k_pass_s = 0.2;
static double g_pool[POOL_LEN];
static uint8_t g_buf[1024];
static pcc_arm_t g_arm;
static pcc_plan_store_t g_plan;
static pcc_plan_player_t g_player;
static pcc_tick_t g_tick;
static pcc_supervisor_t g_sup;
volatile int32_t g_result;
volatile double g_phi0;

static void arm_setup(pcc_arm_t *arm) {
  memset(arm, 0, sizeof *arm);
  arm->n_joints = N_JOINTS;
  for (int i = 0; i < N_JOINTS; ++i) {
    arm->link_length[i] = 0.46;
    arm->link_weight[i] = 0.46;
    arm->com_fraction[i] = 0.5;
    arm->qp_min[i] = -3.0;
    arm->qp_max[i] = 3.0;
    arm->vsa[i].kind = PCC_VSA_EXPONENTIAL;
    arm->vsa[i].phi_min = 0.0;
    arm->vsa[i].phi_max = 1.5707963267948966;
    arm->vsa[i].qc_min = 0.001;
    arm->vsa[i].qc_max = 10.0;
  }
  arm->gravity_on = 1;
  arm->gravity_dir_W[0] = 0.0;
  arm->gravity_dir_W[1] = -1.0;
}

/* Knot i of the static plan: q fixed, x = f(q), every derivative zero; its own CRC last. */
static int knot_encode(int64_t i, const double *q, const double *x) {
  double v[N_V];
  memset(v, 0, sizeof v);
  for (int j = 0; j < N_Q; ++j) v[j] = q[j];
  for (int j = 0; j < M_X; ++j) v[3 * N_Q + j] = x[j];
  pcc_plan_knot_t k;
  memset(&k, 0, sizeof k);
  k.index = i;
  k.s = (double)i / (double)(N_KNOTS - 1);
  k.n_v = N_V;
  k.v = v;
  static uint8_t no_next; /* n_next = 0: nothing is copied, but not from NULL */
  k.next = &no_next;
  const int len = pcc_plan_knot_t_encode(g_buf, 0, (int)sizeof g_buf, &k);
  if (len < 4) return -1;
  const uint32_t crc = pcc_crc32_update(0, g_buf, (size_t)len - 4u);
  for (int b = 0; b < 4; ++b) g_buf[len - 4 + b] = (uint8_t)(crc >> (24 - 8 * b));
  return len;
}

static int header_encode(uint32_t knots_crc) {
  pcc_plan_header_t h;
  memset(&h, 0, sizeof h);
  h.format_version = PCC_PLAN_HEADER_T_FORMAT_VERSION;
  memcpy(h.arm_name, k_arm_name, sizeof k_arm_name);
  h.arm_crc32 = (int32_t)pcc_arm_crc32(&g_arm);
  h.n_joints = N_JOINTS;
  h.m_p = M_P;
  h.n_q = N_Q;
  h.m_x = M_X;
  h.dt_us = DT_US;
  h.knot_count = N_KNOTS;
  h.s_end = 1.0;
  h.turns = 1;
  h.pass_s = k_pass_s;
  h.duration_s = k_pass_s;
  h.homotopy_class = -1;
  h.knots_crc32 = (int32_t)knots_crc;
  return pcc_plan_header_t_encode(g_buf, 0, (int)sizeof g_buf, &h);
}

static int plan_load(const double *q, const double *x) {
  uint32_t crc = 0;
  for (int64_t i = 0; i < N_KNOTS; ++i) {
    const int len = knot_encode(i, q, x);
    if (len < 0) return PCC_RT_ERR_DECODE;
    crc = pcc_crc32_update(crc, g_buf, (size_t)len);
  }
  int err = pcc_plan_store_init(&g_plan, &g_arm, k_arm_name, M_P, DT_US, g_pool, POOL_LEN);
  if (err != PCC_RT_OK) return err;
  const int hlen = header_encode(crc);
  if (hlen < 0) return PCC_RT_ERR_DECODE;
  err = pcc_plan_store_header(&g_plan, g_buf, hlen);
  for (int64_t i = 0; i < N_KNOTS && err == PCC_RT_OK; ++i) {
    const int len = knot_encode(i, q, x);
    err = len < 0 ? PCC_RT_ERR_DECODE : pcc_plan_store_knot(&g_plan, g_buf, len);
  }
  if (err == PCC_RT_OK) err = pcc_plan_store_finish(&g_plan);
  return err == PCC_RT_OK ? pcc_plan_player_init(&g_player, &g_plan, 0) : err;
}

static int run(void) {
  arm_setup(&g_arm);
  if (pcc_arm_init(&g_arm, 0) != PCC_OK) return 1;
  const double q[N_Q] = {0.3, 0.6, 0.4, 1.0, 1.0, 1.0};
  double x[M_X];
  if (pcc_forward(&g_arm, M_P, q, x) != PCC_OK) return 2;
  if (plan_load(q, x) != PCC_RT_OK) return 3;

  pcc_tick_cfg_t cfg;
  memset(&cfg, 0, sizeof cfg);
  cfg.arm = &g_arm;
  cfg.m_p = M_P;
  cfg.weight = PCC_TICK_W_ACTUATOR;
  cfg.gain = 200.0;
  cfg.null_gain = 10.0;
  for (int i = 0; i < N_Q; ++i) {
    const int primary = i < N_JOINTS;
    cfg.qd_max[i] = primary ? 10.0 : 200.0;
    cfg.phi_min[i] = primary ? -6.283185307179586 : 0.0;
    cfg.phi_max[i] = primary ? 6.283185307179586 : 1.5707963267948966;
    cfg.phi_rate[i] = 20.0;
  }
  pcc_plan_point_t p, next;
  if (pcc_plan_player_point(&g_player, 0, &p) != PCC_RT_OK) return 4;
  if (pcc_tick_init(&g_tick, &cfg, p.q) != PCC_RT_OK) return 5;
  pcc_sup_cfg_t sup_cfg;
  pcc_sup_cfg_default(&sup_cfg);
  if (pcc_supervisor_init(&g_sup, &sup_cfg) != PCC_RT_OK) return 6;

  int64_t k = 0;
  int failed = 0;
  for (int tick = 0; tick < PCC_ARM_TICKS; ++tick) {
    const pcc_sup_input_t in = {1, 0, failed, 0};
    const int state = pcc_supervisor_process(&g_sup, &in, DT_US);
    failed = 0;
    if (state != PCC_SUP_RUN) continue;
    /* as the runtime plays: the plan at this tick and the next one (held at the last) */
    const int64_t last = g_player.last;
    if (pcc_plan_player_point(&g_player, k < last ? k + 1 : last, &next) != PCC_RT_OK) {
      failed = 1;
      continue;
    }
    const pcc_tick_ref_t ref = {p.q, p.q_dot, p.x, p.x_dot, next.q, 0, next.q_dot, next.q_ddot};
    failed = pcc_tick_process(&g_tick, &ref, DT_US) != PCC_RT_OK;
    if (k < last) {
      p = next;
      ++k;
    }
  }
  g_phi0 = g_tick.phi_cmd[0];
  return g_sup.state == PCC_SUP_RUN && isfinite(g_tick.task_error) ? 0 : 7;
}

int main(void) {
  g_result = run();
  return g_result;
}

/* Entry (linked with -nostartfiles): zero .bss, run, stop. .data is left in place: the image
 * is not copied from flash, so nothing relies on initialized writable data being moved. */
extern char __bss_start__[], __bss_end__[];
void pcc_reset(void) __attribute__((noreturn));
void pcc_reset(void) {
  for (char *b = __bss_start__; b < __bss_end__; ++b) *b = 0;
  (void)main();
  for (;;) {
  }
}
