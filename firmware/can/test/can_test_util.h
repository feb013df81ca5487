// Shared set-up of the CAN tests: configurations, the thesis's exponential VSA and seeded
// random messages inside the wire ranges.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_util.h"

extern "C" {
#include "pcc_can_codec.h"
#include "pcc_can_rx.h"
}

inline pcc_can_cfg_t Cfg(pcc_can_mode_t mode, int n_p, int auth = 0) { return pcc_can_cfg_t{mode, n_p, auth}; }

inline double Lsb(pcc_can_mode_t mode, int vsa) {
  return pcc_can_field_lsb(pcc_can_field(mode, vsa));
}

// The thesis's exponential VSA, its constants derived.
inline pcc_vsa_t ThesisVsa() {
  pcc_vsa_t v = pcc_test::ThesisVsa();
  EXPECT_EQ(pcc_vsa_init(&v), PCC_OK);
  return v;
}

inline pcc_can_rx_cfg_t RxCfg(pcc_can_mode_t mode, int n_p, pcc_can_role_t role) {
  pcc_can_rx_cfg_t c{};
  c.can = Cfg(mode, n_p);
  c.role = role;
  c.period_us = 1000;
  c.hb_timeout_us = 250000;
  for (auto& v : c.vsa) v = ThesisVsa();
  return c;
}

// Uniform values across the whole wire range of each field.
struct Values {
  std::mt19937 rng;
  explicit Values(unsigned seed) : rng(seed) {}
  double Angle(pcc_can_mode_t m) {
    const pcc_can_field_t f = pcc_can_field(m, 0);
    return std::uniform_real_distribution<double>(pcc_can_field_min(f), pcc_can_field_max(f))(rng);
  }
  double Vsa(pcc_can_mode_t m) {
    const pcc_can_field_t f = pcc_can_field(m, 1);
    return std::uniform_real_distribution<double>(0.0, pcc_can_field_max(f))(rng);
  }
  pcc_can_cmd_t Cmd(pcc_can_mode_t m, int n, int64_t tick) {
    pcc_can_cmd_t c{};
    c.tick = tick;
    c.n_q = 2 * n;
    for (int j = 0; j < n; ++j) {
      c.phi[j] = Angle(m);
      c.phi[n + j] = Vsa(m);
    }
    return c;
  }
  pcc_can_state_t State(pcc_can_mode_t m, int n, int64_t seq) {
    pcc_can_state_t s{};
    s.seq = seq;
    s.n_q = 2 * n;
    for (int j = 0; j < n; ++j) {
      s.q[j] = Angle(m);
      s.phi[j] = Angle(m);
      s.phi[n + j] = Vsa(m);
    }
    return s;
  }
};
