// Times one instantaneous step of the model core on the thesis arms: total Jacobian, actuator
// weight W = J_phi^T J_phi, and SNS (the work of one runtime tick without I/O).
//   pcc-bench-sns [--case 3r|5r] [--calls N] [--json]
// With --calls N and no timing output it is the workload for callgrind (instructions per call).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "pcc_actuator.h"
#include "pcc_compliance.h"
#include "pcc_sns.h"
}

namespace {

struct Case {
  pcc_arm_t arm{};
  int m_p = 2;
  double q[PCC_MAX_Q] = {};
  double x_dot[PCC_MAX_X] = {};
};

pcc_vsa_t ThesisVsa() {
  pcc_vsa_t v{};
  v.kind = PCC_VSA_EXPONENTIAL;
  v.phi_max = M_PI / 2;
  v.qc_min = 0.001;
  v.qc_max = 10.0;
  return v;
}

// 3R block arm at q0a (sec. 2.5.3), gravity on: n = 6, m = 5.
Case Case3R() {
  Case c;
  const double l[3] = {0.46, 0.43, 0.11};
  c.arm.n_joints = 3;
  for (int i = 0; i < 3; ++i) {
    c.arm.link_length[i] = l[i];
    c.arm.link_weight[i] = l[i];
    c.arm.com_fraction[i] = 0.5;
    c.arm.qp_min[i] = -INFINITY;
    c.arm.qp_max[i] = INFINITY;
    c.arm.vsa[i] = ThesisVsa();
  }
  c.arm.gravity_on = 1;
  c.arm.gravity_dir_W[1] = -1.0;
  const double q[6] = {1.846, -2.595, 0.749, 0.187, 0.0676, 5.86};
  std::memcpy(c.q, q, sizeof q);
  const double xd[5] = {0.4, 0.0, 0.2, 0.0, 0.0};
  std::memcpy(c.x_dot, xd, sizeof xd);
  c.m_p = 2;
  return c;
}

// 5R general planar arm at its start (sec. 2.6.1), no gravity: n = 10, m = 9.
Case Case5R() {
  Case c;
  const double l[5] = {0.4, 0.3, 0.15, 0.1, 0.05};
  c.arm.n_joints = 5;
  for (int i = 0; i < 5; ++i) {
    c.arm.link_length[i] = l[i];
    c.arm.qp_min[i] = -INFINITY;
    c.arm.qp_max[i] = INFINITY;
    c.arm.vsa[i] = ThesisVsa();
  }
  const double d = M_PI / 180;
  const double q[10] = {62.7 * d, -135.6 * d, -45.9 * d, -68.5 * d, -82.7 * d, 4.85, 0.654, 0.339, 3.76, 0.397};
  std::memcpy(c.q, q, sizeof q);
  const double xd[9] = {0.4, 0, 0, -0.05, 0, 0, -0.05, 0, 0};
  std::memcpy(c.x_dot, xd, sizeof xd);
  c.m_p = 3;
  return c;
}

struct Step {
  pcc_mat_t J, W;
  pcc_sns_ws_t ws;
  double lo[PCC_MAX_Q], hi[PCC_MAX_Q], qd[PCC_MAX_Q];
};

int DoStep(const Case& c, Step* s) {
  const int n = 2 * c.arm.n_joints;
  pcc_total_jacobian(&c.arm, c.m_p, c.q, &s->J);
  pcc_actuator_weight(&c.arm, c.q, &s->W);
  const double dt = 1e-3;
  for (int i = 0; i < n; ++i) {
    double qmin = -INFINITY, qmax = INFINITY;
    if (i >= c.arm.n_joints) {
      qmin = c.arm.vsa[i - c.arm.n_joints].qc_min;
      qmax = c.arm.vsa[i - c.arm.n_joints].qc_max;
    }
    s->lo[i] = (qmin - c.q[i]) / dt;
    s->hi[i] = (qmax - c.q[i]) / dt;
  }
  pcc_sns_problem_t p{&s->J, &s->W, c.x_dot, nullptr, s->lo, s->hi, 0.0, nullptr, 1, nullptr, 0};
  pcc_sns_result_t r;
  return pcc_sns_solve(&p, s->qd, &r, &s->ws);
}

}  // namespace

int main(int argc, char** argv) {
  std::string which = "3r";
  long calls = 20000;
  bool json = false, quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--case" && i + 1 < argc) which = argv[++i];
    else if (a == "--calls" && i + 1 < argc) calls = std::atol(argv[++i]);
    else if (a == "--json") json = true;
    else if (a == "--quiet") quiet = true;
    else {
      std::fprintf(stderr, "usage: pcc-bench-sns [--case 3r|5r] [--calls N] [--json] [--quiet]\n");
      return 2;
    }
  }
  if (which != "3r" && which != "5r") {
    std::fprintf(stderr, "pcc-bench-sns: --case: expected 3r or 5r, got '%s'\n", which.c_str());
    return 2;
  }
  if (calls < 0) calls = 0;
  Case c = which == "3r" ? Case3R() : Case5R();
  if (pcc_arm_init(&c.arm, nullptr) != PCC_OK) return 3;
  static Step s;  // preallocated: the step itself allocates nothing
  if (quiet) {
    for (long k = 0; k < calls; ++k) {
      if (DoStep(c, &s) != PCC_OK) return 1;
    }
    return 0;
  }
  std::vector<double> us(static_cast<size_t>(calls));
  for (long k = 0; k < calls; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const int err = DoStep(c, &s);
    const auto t1 = std::chrono::steady_clock::now();
    if (err != PCC_OK) return 1;
    us[k] = std::chrono::duration<double, std::micro>(t1 - t0).count();
  }
  if (calls == 0) return 0;
  std::sort(us.begin(), us.end());
  const double med = us[us.size() / 2];
  const double p99 = us[std::min(us.size() - 1, static_cast<size_t>(0.99 * us.size()))];
  const int n = 2 * c.arm.n_joints, m = pcc_task_m(c.m_p);
  if (json) {
    std::printf("{\"case\": \"%s\", \"n\": %d, \"m\": %d, \"calls\": %ld, \"median_us\": %.3f, \"p99_us\": %.3f, "
                "\"max_us\": %.3f}\n", which.c_str(), n, m, calls, med, p99, us.back());
  } else {
    std::printf("%s (n = %d, m = %d): median %.2f us, p99 %.2f us over %ld calls\n", which.c_str(), n, m, med, p99,
                calls);
  }
  return 0;
}
