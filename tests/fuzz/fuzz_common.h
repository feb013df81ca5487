// Shared pieces of the fuzz targets: the shipped 3R arm (arms/anthropomorphic_3r.yaml, read once
// at init), the encoded messages of small compact plans for it (a header, then knots), and the
// checks of a complete plan store and of what it and the player evaluate.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz_check.h"

extern "C" {
#include "pcc_compliance.h"
#include "pcc_crc32.h"
#include "pcc_plan_arm.h"
#include "pcc_plan_header_t.h"
#include "pcc_plan_knot_t.h"
#include "pcc_plan_player.h"
#include "pcc_plan_store.h"
#include "pcc_rt_arm_file.h"
}

#ifndef PCC_FUZZ_ARM_CONFIG
#error "PCC_FUZZ_ARM_CONFIG names the arm file the targets are built for"
#endif

namespace pcc_fuzz {

// The arm configuration every target uses; aborts if the shipped arm file does not parse.
inline const pcc_rt_config_t& Arm() {
  static pcc_rt_config_t cfg = [] {
    pcc_rt_config_t c{};
    char why[256];
    if (pcc_rt_arm_file_load(PCC_FUZZ_ARM_CONFIG, &c, why, sizeof why) != PCC_RT_OK) {
      std::fprintf(stderr, "fuzz init: %s\n", why);
      std::abort();
    }
    return c;
  }();
  cfg.tick.arm = &cfg.arm;  // the copy's own arm
  return cfg;
}

// The start of every plan the targets build: inside the joint limits, away from singularity.
inline std::vector<double> RestQ(const pcc_arm_t& arm) {
  const int n_p = arm.n_joints;
  std::vector<double> q(2 * n_p);
  for (int j = 0; j < n_p; ++j) {
    q[j] = j == 0 ? 0.4 : -0.5;
    q[n_p + j] = std::sqrt(arm.vsa[j].qc_min * arm.vsa[j].qc_max);
  }
  return q;
}

template <typename T>
std::vector<uint8_t> Encode(const T& msg, int (*size)(const T*),
                            int (*encode)(void*, int, int, const T*)) {
  std::vector<uint8_t> b(static_cast<size_t>(size(&msg)));
  if (encode(b.data(), 0, static_cast<int>(b.size()), &msg) < 0) std::abort();
  return b;
}

inline std::vector<uint8_t> EncodeHeader(const pcc_plan_header_t& h) {
  return Encode(h, pcc_plan_header_t_encoded_size, pcc_plan_header_t_encode);
}

// A knot's own CRC: its last 4 bytes, big-endian, over the bytes before them.
inline void SetKnotCrc(std::vector<uint8_t>* b) {
  if (b->size() < 4) return;
  const size_t n = b->size() - 4;
  const uint32_t crc = pcc_crc32_update(0, b->data(), n);
  for (int i = 0; i < 4; ++i) (*b)[n + i] = static_cast<uint8_t>(crc >> (24 - 8 * i));
}

// pcc.plan_knot_t as the planner writes it: the generated encoder, then its own CRC.
inline std::vector<uint8_t> EncodeKnot(int64_t index, double s, std::vector<double> v) {
  pcc_plan_knot_t k{};
  k.index = index;
  k.s = s;
  k.n_v = static_cast<int16_t>(v.size());
  k.v = v.data();
  uint8_t no_next = 0;  // n_next = 0: the encoder copies nothing, but not from NULL
  k.next = &no_next;
  std::vector<uint8_t> b = Encode(k, pcc_plan_knot_t_encoded_size, pcc_plan_knot_t_encode);
  SetKnotCrc(&b);
  return b;
}

// A small plan for the arm of Arm() at 1 kHz. Not periodic: the first joint turns at `speed`
// rad/s over `turns` passes (0: the plan holds still). Periodic: one pass in which the first
// joint swings by `swing` sin(2 pi s), played `turns` times. x follows from the forward
// kinematics, its derivatives in s by central differences.
struct PlanShape {
  int knots = 5;
  double pass_s = 0.004;
  double ramp_s = 0.0;
  int turns = 1;
  bool periodic = false;
  double speed = 0.0;
  double swing = 0.0;
};

// 3 (n_q + m_x): the values of one knot of a plan for Arm(); a knot takes one double more.
inline int KnotValueCount() {
  const pcc_rt_config_t& cfg = Arm();
  return 3 * (2 * cfg.arm.n_joints + pcc_task_m(cfg.tick.m_p));
}

// The knot values at path coordinate s: [q, dq/ds, d2q/ds2, x, dx/ds, d2x/ds2].
inline std::vector<double> KnotValues(const PlanShape& p, double s) {
  const pcc_rt_config_t& cfg = Arm();
  const int n_q = 2 * cfg.arm.n_joints, m_x = pcc_task_m(cfg.tick.m_p);
  if (p.periodic && s >= 1.0) s = 0.0;  // the pass closes exactly: its last knot is its first
  const double w = 2.0 * M_PI;
  auto q_at = [&](double u, std::vector<double>* q) {
    *q = RestQ(cfg.arm);
    (*q)[0] += p.periodic ? p.swing * std::sin(w * u) : p.speed * p.pass_s * u;
  };
  std::vector<double> v(3 * (n_q + m_x), 0.0);
  std::vector<double> q;
  q_at(s, &q);
  for (int i = 0; i < n_q; ++i) v[i] = q[i];
  v[n_q] = p.periodic ? p.swing * w * std::cos(w * s) : p.speed * p.pass_s;
  v[2 * n_q] = p.periodic ? -p.swing * w * w * std::sin(w * s) : 0.0;
  const double h = 1e-4;
  double x[3][PCC_MAX_X];
  for (int k = 0; k < 3; ++k) {
    q_at(s + (k - 1) * h, &q);
    if (pcc_forward(&cfg.arm, cfg.tick.m_p, q.data(), x[k]) != PCC_OK) std::abort();
  }
  double* xv = v.data() + 3 * n_q;
  for (int i = 0; i < m_x; ++i) {
    xv[i] = x[1][i];
    xv[m_x + i] = (x[2][i] - x[0][i]) / (2 * h);
    xv[2 * m_x + i] = (x[2][i] - 2 * x[1][i] + x[0][i]) / (h * h);
  }
  return v;
}

// s of knot i of `count` spread evenly over [0, s_end].
inline double KnotS(int64_t i, int64_t count, double s_end) {
  return i + 1 >= count ? s_end : s_end * static_cast<double>(i) / static_cast<double>(count - 1);
}

// The header of a plan of this shape (its knots CRC left 0).
inline pcc_plan_header_t Header(const PlanShape& p) {
  const pcc_rt_config_t& cfg = Arm();
  pcc_plan_header_t h{};
  h.format_version = PCC_PLAN_HEADER_T_FORMAT_VERSION;
  pcc_plan_header_set_arm(&h, &cfg.arm, cfg.name);
  h.m_p = cfg.tick.m_p;
  h.n_q = 2 * cfg.arm.n_joints;
  h.m_x = pcc_task_m(cfg.tick.m_p);
  h.dt_us = 1000;
  h.knot_count = p.knots;
  h.periodic = p.periodic ? 1 : 0;
  h.s_end = p.periodic ? 1.0 : p.turns;
  h.turns = p.turns;
  h.pass_s = p.pass_s;
  h.ramp_s = p.ramp_s;
  h.duration_s = p.turns * p.pass_s + p.ramp_s;
  h.homotopy_class = -1;
  return h;
}

// The encoded messages of the plan: the header first (its knots CRC set), then the knots.
inline std::vector<std::vector<uint8_t>> MakePlan(const PlanShape& p) {
  pcc_plan_header_t h = Header(p);
  std::vector<std::vector<uint8_t>> frames(1);
  uint32_t crc = 0;
  for (int64_t i = 0; i < p.knots; ++i) {
    const double s = KnotS(i, p.knots, h.s_end);
    frames.push_back(EncodeKnot(i, s, KnotValues(p, s)));
    crc = pcc_crc32_update(crc, frames.back().data(), frames.back().size());
  }
  h.knots_crc32 = static_cast<int32_t>(crc);
  frames[0] = EncodeHeader(h);
  return frames;
}

inline bool Finite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// Every knot a store holds, whole or streamed: finite, s from 0 increasing, at most s_end, the
// newest at s_last; nothing outside [first, loaded).
inline void CheckKnots(const pcc_plan_store_t& st) {
  FUZZ_CHECK(st.have_header && st.stride == 1 + 3 * (st.n_q + st.m_x) && st.capacity >= 3);
  FUZZ_CHECK(st.first >= 0 && st.first <= st.loaded && st.loaded - st.first <= st.capacity);
  FUZZ_CHECK(static_cast<size_t>(st.capacity) * st.stride <= st.pool_len);
  double s_prev = -1.0;
  for (int64_t i = st.first; i < st.loaded; ++i) {
    const double* k = pcc_plan_store_knot_at(&st, i);
    FUZZ_CHECK(k != nullptr && Finite(k, st.stride));
    FUZZ_CHECK(i == 0 ? k[0] == 0.0 : k[0] > s_prev);
    FUZZ_CHECK(k[0] <= st.s_end);
    if (i + 1 == st.loaded) FUZZ_CHECK(k[0] == st.s_last);
    s_prev = k[0];
  }
  FUZZ_CHECK(pcc_plan_store_knot_at(&st, st.loaded) == nullptr);
  FUZZ_CHECK(st.first == 0 || pcc_plan_store_knot_at(&st, st.first - 1) == nullptr);
}

// A complete store: every knot the header announced, its CRC, the last knot at s_end, a
// periodic pass closed (its last knot the first plus the winding).
inline void CheckCompleteStore(const pcc_plan_store_t& st) {
  FUZZ_CHECK(st.complete && st.loaded == st.knot_count && st.crc == st.crc_expected);
  FUZZ_CHECK(st.knot_count >= 2 && st.s_last == st.s_end);
  CheckKnots(st);
  if (st.periodic) {
    FUZZ_CHECK(st.first == 0 && st.s_end == 1.0);
    const double* a = pcc_plan_store_knot_at(&st, 0);
    const double* b = pcc_plan_store_knot_at(&st, st.loaded - 1);
    for (int i = 1; i < st.stride; ++i) {
      const double w = i <= st.n_q ? st.winding[i - 1] : 0.0;
      FUZZ_CHECK(std::fabs(b[i] - (a[i] + w)) <= 1e-12 * (1.0 + std::fabs(b[i])));
    }
  }
}

// Knot values, spacing and winding for which the interpolant and the passes played after one
// another have no reason to overflow: then every evaluation must be finite.
inline bool Moderate(const pcc_plan_store_t& st) {
  if (!(st.s_end <= 1e6)) return false;
  for (int i = 0; i < st.n_q; ++i) {
    if (!(std::fabs(st.winding[i]) <= 1e6)) return false;
  }
  for (int64_t i = st.first; i < st.loaded; ++i) {
    const double* k = pcc_plan_store_knot_at(&st, i);
    for (int j = 1; j < st.stride; ++j) {
      if (!(std::fabs(k[j]) <= 1e6)) return false;
    }
    if (i > st.first && !(k[0] - pcc_plan_store_knot_at(&st, i - 1)[0] >= 1e-6)) return false;
  }
  return true;
}

// One evaluation at s with a given hint against one from the oldest knot: the segment found
// holds s, inside s the two agree bit for bit, at its start the interpolant is the knot.
inline void CheckEvalAt(const pcc_plan_store_t& st, double s, int64_t hint) {
  const int nv = 3 * (st.n_q + st.m_x);
  double a[3 * (PCC_MAX_Q + PCC_MAX_X)], b[3 * (PCC_MAX_Q + PCC_MAX_X)];
  int64_t h_a = hint, h_b = st.first;
  const int err_a = pcc_plan_store_eval(&st, s, &h_a, a);
  const int err_b = pcc_plan_store_eval(&st, s, &h_b, b);
  FUZZ_CHECK(err_a == err_b);
  if (!std::isfinite(s)) {
    FUZZ_CHECK(err_a == PCC_RT_ERR_ARG);
    return;
  }
  if (st.loaded < 2) {
    FUZZ_CHECK(err_a == PCC_RT_ERR_DRY);
    return;
  }
  const double sc = s < 0.0 ? 0.0 : s > st.s_end ? st.s_end : s;
  if (sc > st.s_last) {
    FUZZ_CHECK(err_a == PCC_RT_ERR_DRY);
    return;
  }
  if (sc < pcc_plan_store_knot_at(&st, st.first)[0]) {
    FUZZ_CHECK(err_a == PCC_RT_ERR_ORDER);
    return;
  }
  FUZZ_CHECK(err_a == PCC_RT_OK);
  for (int64_t h : {h_a, h_b}) {
    FUZZ_CHECK(h >= st.first && h <= st.loaded - 2);
    FUZZ_CHECK(pcc_plan_store_knot_at(&st, h)[0] <= sc && sc <= pcc_plan_store_knot_at(&st, h + 1)[0]);
  }
  const double* k = pcc_plan_store_knot_at(&st, h_a);
  if (sc > k[0] && sc < pcc_plan_store_knot_at(&st, h_a + 1)[0]) {
    FUZZ_CHECK(h_a == h_b && std::memcmp(a, b, sizeof(double) * nv) == 0);
  }
  const bool moderate = Moderate(st);
  if (moderate) FUZZ_CHECK(Finite(a, nv));
  if (moderate && sc == k[0]) {
    for (int i = 0; i < st.n_q; ++i) FUZZ_CHECK(a[i] == k[1 + i]);
    for (int i = 0; i < st.m_x; ++i) FUZZ_CHECK(a[3 * st.n_q + i] == k[1 + 3 * st.n_q + i]);
  }
}

// Whether the player's last tick, T / dt, is a number of ticks an int64_t holds (or the plan has
// no end): the store refuses a pass shorter than a tick and a plan of more ticks than a double
// counts exactly, so this holds for every plan it took.
inline bool LastTickFits(const pcc_plan_player_t& pl) {
  const double ticks = pl.law.total_s * 1e6 / static_cast<double>(pl.dt_us);
  return !std::isfinite(pl.law.total_s) || ticks < 9.2e18;
}

// The plan at tick k of a player: the index held at the last tick, t inside the pass, finite
// values on a moderate plan played at a moderate pace; a tick the knots cover plays.
inline int CheckPoint(pcc_plan_player_t* pl, int64_t k) {
  pcc_plan_point_t p;
  FUZZ_CHECK(LastTickFits(*pl));
  const bool covered = pcc_plan_player_covers(pl, k);
  const int err = pcc_plan_player_point(pl, k, &p);
  FUZZ_CHECK(err == PCC_RT_OK || err == PCC_RT_ERR_DRY);
  if (covered) FUZZ_CHECK(err == PCC_RT_OK);
  if (err != PCC_RT_OK) return err;
  FUZZ_CHECK(p.index == (k < pl->last ? k : pl->last));
  FUZZ_CHECK(p.t >= 0.0 && p.t <= 1.0 && p.s >= 0.0);
  const pcc_plan_store_t& st = *pl->plan;
  const bool law_moderate = pl->law.pass_s >= 1e-4 && (pl->law.ramp_s == 0.0 || pl->law.ramp_s >= 1e-4);
  if (Moderate(st) && law_moderate && k <= 10000000) {
    FUZZ_CHECK(std::isfinite(p.tau) && std::isfinite(p.s));
    FUZZ_CHECK(Finite(p.q, st.n_q) && Finite(p.q_dot, st.n_q) && Finite(p.q_ddot, st.n_q));
    FUZZ_CHECK(Finite(p.x, st.m_x) && Finite(p.x_dot, st.m_x));
  }
  return err;
}

}  // namespace pcc_fuzz
