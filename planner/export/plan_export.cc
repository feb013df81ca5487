#include "export/plan_export.h"

#include <lcm/eventlog.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <vector>

#include "model/errors.h"
#include "model/spline.h"

extern "C" {
#include "pcc_channels.h"
#include "pcc_crc32.h"
#include "pcc_hermite.h"
#include "pcc_plan_sign.h"
#include "pcc_plan_signature_t.h"
#include "pcc_plan_arm.h"
#include "pcc_plan_header_t.h"
#include "pcc_plan_player.h"
#include "pcc_plan_store.h"
#include "pcc_time_law.h"
}

namespace pcc {
namespace {

// The path and the task at one knot, derivatives per unit of path time t.
struct Knot {
  VectorXd q, q_s, q_ss, x, x_s, x_ss;
};

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// The errors of an interpolated point (q_H, x_H) against the path and the task at t.
struct PointError {
  double position = 0.0, compliance = 0.0, reference = 0.0, joint = 0.0, task = 0.0;
  void Max(const PointError& o) {
    position = std::max(position, o.position);
    compliance = std::max(compliance, o.compliance);
    reference = std::max(reference, o.reference);
    joint = std::max(joint, o.joint);
    task = std::max(task, o.task);
  }
  bool Within(const KnotBudget& b) const {
    return position <= b.position && compliance <= b.compliance && reference <= b.reference && joint <= b.joint;
  }
  std::string Worst(const KnotBudget& b) const {
    if (position > b.position) return "task position error " + Num(position) + " > " + Num(b.position);
    if (compliance > b.compliance) return "relative compliance error " + Num(compliance) + " > " + Num(b.compliance);
    if (reference > b.reference) return "task reference error " + Num(reference) + " > " + Num(b.reference);
    return "joint deviation " + Num(joint) + " > " + Num(b.joint);
  }
};

class KnotMaker {
 public:
  KnotMaker(const Model& model, const TaskPath& task, const PlannedPath& path, double dt_task)
      : model_(model), task_(task), path_(path), dt_task_(dt_task) {}

  VectorXd Q(double t) const { return path_.Q(t); }
  VectorXd Slope(double t, const VectorXd& q) const { return path_.Slope(t, q, dt_task_); }

  // Value, slope and a second derivative at t: q'' by differences of the slope, made
  // consistent with the task to second order, J q'' = x'' - (dJ/dt) q', so that the
  // interpolant's task error vanishes to third order at both knots of a segment.
  Knot Make(double t) const {
    Knot k;
    k.q = Q(t);
    k.q_s = Slope(t, k.q);
    k.x = task_.X(t);
    k.x_s = task_.XDot(t);
    auto slope_at = [&](double u) { return Slope(u, Q(u)); };
    auto xdot_at = [&](double u) { return task_.XDot(u); };
    VectorXd est = Derivative(slope_at, t, k.q_s);
    k.x_ss = Derivative(xdot_at, t, k.x_s);
    const MatrixXd J = model_.Jacobian(k.q);
    const double eps = 1e-6 / std::max(1.0, k.q_s.lpNorm<Eigen::Infinity>());
    const VectorXd curvature =
        (model_.Jacobian(k.q + eps * k.q_s) - model_.Jacobian(k.q - eps * k.q_s)) * k.q_s / (2.0 * eps);
    const VectorXd residual = k.x_ss - curvature - J * est;
    k.q_ss = est + J.transpose() * (J * J.transpose()).ldlt().solve(residual);
    return k;
  }

  // The interpolant's errors at t (q_H, x_H on the pass, without winding).
  PointError Error(double t, const VectorXd& q_h, const VectorXd& x_h, const VectorXd& q_true) const {
    const int m_p = model_.m_p(), m_c = model_.m() - m_p;
    const VectorXd x = task_.X(t);
    const VectorXd e = model_.TaskError(q_h, x);
    PointError pe;
    pe.task = e.norm();
    pe.position = e.head(m_p).norm();
    const VectorXd dx = x_h - x;
    pe.reference = dx.head(m_p).norm();
    if (m_c > 0) {
      const double size = x.tail(m_c).norm();
      pe.compliance = e.tail(m_c).norm() / size;
      pe.reference = std::max(pe.reference, dx.tail(m_c).norm() / size);
    }
    pe.joint = (q_h - q_true).lpNorm<Eigen::Infinity>();
    return pe;
  }

 private:
  // d/dt of f at t, f(t) = f0 given: central differences, one-sided within h of the ends.
  template <class F>
  static VectorXd Derivative(const F& f, double t, const VectorXd& f0) {
    const double h = 1e-5;
    if (t - h < 0.0) return (-3.0 * f0 + 4.0 * f(t + h) - f(t + 2.0 * h)) / (2.0 * h);
    if (t + h > 1.0) return (3.0 * f0 - 4.0 * f(t - h) + f(t - 2.0 * h)) / (2.0 * h);
    return (f(t + h) - f(t - h)) / (2.0 * h);
  }

  const Model& model_;
  const TaskPath& task_;
  const PlannedPath& path_;
  double dt_task_;
};

// The interpolant between knots a (at t_a) and b (at t_b), at t.
void Interpolate(double t_a, const Knot& a, double t_b, const Knot& b, double t, VectorXd* q, VectorXd* x) {
  q->resize(a.q.size());
  x->resize(a.x.size());
  pcc_hermite5(static_cast<int>(a.q.size()), t_a, a.q.data(), a.q_s.data(), a.q_ss.data(), t_b, b.q.data(),
               b.q_s.data(), b.q_ss.data(), t, q->data(), nullptr, nullptr);
  pcc_hermite5(static_cast<int>(a.x.size()), t_a, a.x.data(), a.x_s.data(), a.x_ss.data(), t_b, b.x.data(),
               b.x_s.data(), b.x_ss.data(), t, x->data(), nullptr, nullptr);
}

using KnotMap = std::map<double, Knot>;

// Halves every segment of `knots` whose interpolant misses the budget at its test points (7
// inside each), until all meet it.
void Refine(const KnotMaker& maker, const KnotBudget& budget, KnotMap* knots) {
  std::vector<std::pair<double, double>> pending;  // segments to test
  for (auto it = knots->begin(); std::next(it) != knots->end(); ++it) pending.emplace_back(it->first, std::next(it)->first);
  while (!pending.empty()) {
    const auto [a, b] = pending.back();
    pending.pop_back();
    const Knot &ka = knots->at(a), &kb = knots->at(b);
    PointError worst;
    for (int i = 1; i < 8; ++i) {
      const double t = a + (b - a) * i / 8.0;
      VectorXd q, x;
      Interpolate(a, ka, b, kb, t, &q, &x);
      worst.Max(maker.Error(t, q, x, maker.Q(t)));
    }
    if (worst.Within(budget)) continue;
    if (b - a <= budget.min_step) {
      throw InputError("plan: knots " + Num(b - a) + " apart near t = " + Num(a) + " still miss the interpolation budget (" +
                       worst.Worst(budget) + ")");
    }
    const double mid = 0.5 * (a + b);
    knots->emplace(mid, maker.Make(mid));
    pending.emplace_back(a, mid);
    pending.emplace_back(mid, b);
  }
}

// A knot's values as pcc.plan_knot_t packs them.
std::vector<double> KnotValues(const Knot& k) {
  std::vector<double> v;
  for (const VectorXd* part : {&k.q, &k.q_s, &k.q_ss, &k.x, &k.x_s, &k.x_ss}) v.insert(v.end(), part->data(), part->data() + part->size());
  return v;
}

// pcc.plan_knot_t with its own CRC (and, signed, the hash of the next knot), by the runtime's
// writer of the wire format.
std::vector<uint8_t> EncodeKnot(long index, double s, const std::vector<double>& v, const uint8_t* next = nullptr) {
  std::vector<uint8_t> buf(31 + 8 * v.size() + (next != nullptr ? PCC_PLAN_NEXT_LEN : 0));
  const int len = pcc_plan_knot_encode(buf.data(), static_cast<int>(buf.size()), index, s, v.data(), static_cast<int>(v.size()),
                                       next);
  if (len != static_cast<int>(buf.size())) throw std::logic_error("plan export: knot encoding refused");
  return buf;
}

void WriteEvent(lcm_eventlog_t* log, const char* channel, int64_t utime, const std::vector<uint8_t>& buf) {
  lcm_eventlog_event_t ev{};
  ev.timestamp = utime;
  ev.channellen = static_cast<int32_t>(std::strlen(channel));
  ev.channel = const_cast<char*>(channel);
  ev.datalen = static_cast<int32_t>(buf.size());
  ev.data = const_cast<uint8_t*>(buf.data());
  if (lcm_eventlog_write_event(log, &ev) != 0) throw InputError("plan: write failed");
}

// The plan time at which the time law reaches progress s (bisection; s in [0, N]).
double PlanTimeAt(const pcc_time_law_t& law, double s) {
  double lo = 0.0, hi = law.total_s;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    double p;
    pcc_time_law_eval(&law, mid, &p, nullptr, nullptr);
    (p < s ? lo : hi) = mid;
  }
  return hi;
}

// One tick against the joint rate bounds: x_dot and q_dot per second of plan time.
void CheckRates(const Model& model, VelocitySolver* solver, const ExecutionSpec& exec, const VectorXd& q,
                const VectorXd& x_dot, const VectorXd& q_dot, double dt, double tau, double t, RateCheck* rc) {
  const int n = model.n();
  VectorXd lo(n), hi(n), qd;
  for (int i = 0; i < n; ++i) {
    const double bound = i < model.n_p() ? exec.angle_rate : exec.compliance_rate;
    // as the runtime's tick: the rate bound and the joint limits over one tick
    lo(i) = std::max(-bound, std::min(0.0, (model.q_min()(i) - q(i)) / dt));
    hi(i) = std::min(bound, std::max(0.0, (model.q_max()(i) - q(i)) / dt));
    if (std::isfinite(bound)) rc->plan_rate_max = std::max(rc->plan_rate_max, std::abs(q_dot(i)) / bound);
  }
  pcc_sns_result_t res;
  if (solver->SolveScaled(q, x_dot, lo, hi, &qd, &res) != PCC_OK) {
    throw InputError("plan: no joint velocity at t = " + std::to_string(t) + " for the rate check");
  }
  const double s = res.status == PCC_SNS_SCALED ? res.scale : res.status == PCC_SNS_RANK_DEFICIENT ? 0.0 : 1.0;
  if (s >= 1.0) return;
  // a run goes on while the ticks before it were scaled too
  if (rc->runs.empty() || rc->runs.back().tau_end < tau - 1.5 * dt) rc->runs.push_back({tau, tau, t, t, s, 0});
  ScaledRun& run = rc->runs.back();
  run.tau_end = tau;
  run.t_end = t;
  run.min_scale = std::min(run.min_scale, s);
  run.samples++;
  rc->scaled_samples++;
  if (s < rc->min_scale) {
    rc->min_scale = s;
    rc->tau_min_scale = tau;
    rc->t_min_scale = t;
  }
}

// The plan as written: header and knot messages, and where each knot is published.
struct Encoded {
  pcc_plan_header_t header{};
  std::vector<uint8_t> header_bytes;
  std::vector<double> s;                  // knot i's path coordinate
  std::vector<std::vector<double>> v;     // and values
  std::vector<std::vector<uint8_t>> knots;
  std::vector<int64_t> utimes;
};

// The header's CRC over the encoded knots, and the header encoded.
void EncodeHeader(Encoded* enc) {
  uint32_t crc = 0;
  for (const auto& k : enc->knots) crc = pcc_crc32_update(crc, k.data(), k.size());
  enc->header.knots_crc32 = static_cast<int32_t>(crc);
  enc->header_bytes.resize(pcc_plan_header_t_encoded_size(&enc->header));
  pcc_plan_header_t_encode(enc->header_bytes.data(), 0, static_cast<int>(enc->header_bytes.size()), &enc->header);
}

// Signs the plan (pcc_plan_sign.h): each knot encoded again, last to first, with the hash of the
// one after it; the header's CRC over the knots follows; the signature covers the header and the
// chain's head, and is checked with the runtime's verifier. Returns the encoded
// pcc.plan_signature_t.
std::vector<uint8_t> SignPlan(const std::array<uint8_t, 32>& seed, Encoded* enc, std::string* signer) {
  uint8_t next[PCC_PLAN_HASH_LEN] = {};
  for (size_t i = enc->knots.size(); i-- > 0;) {
    enc->knots[i] = EncodeKnot(static_cast<long>(i), enc->s[i], enc->v[i], next);
    pcc_plan_knot_hash(enc->knots[i].data(), static_cast<int>(enc->knots[i].size()), next);
  }
  EncodeHeader(enc);
  pcc_plan_signature_t sig{};
  if (pcc_plan_sign(seed.data(), enc->header_bytes.data(), static_cast<int>(enc->header_bytes.size()), next,
                    sig.public_key, sig.signature) != 0) {
    throw InputError("plan: cannot sign (libsodium did not start)");
  }
  std::memcpy(sig.chain_head, next, sizeof next);
  std::vector<uint8_t> out(static_cast<size_t>(pcc_plan_signature_t_encoded_size(&sig)));
  pcc_plan_signature_t_encode(out.data(), 0, static_cast<int>(out.size()), &sig);

  // read back as pcc-rt --trust-key reads it
  pcc_plan_verify_t v;
  const uint8_t(*keys)[PCC_KEY_LEN] = &sig.public_key;
  bool ok = pcc_plan_verify_init(&v, keys, 1) == 0 &&
            pcc_plan_verify_frame(&v, PCC_CH_PLAN_HEADER, enc->header_bytes.data(), static_cast<int>(enc->header_bytes.size())) == PCC_VERIFY_PASS &&
            pcc_plan_verify_frame(&v, PCC_CH_PLAN_SIGNATURE, out.data(), static_cast<int>(out.size())) == PCC_VERIFY_TAKEN;
  for (size_t i = 0; ok && i < enc->knots.size(); ++i) {
    const auto& k = enc->knots[i];
    ok = pcc_plan_verify_frame(&v, PCC_CH_PLAN_KNOT, k.data(), static_cast<int>(k.size())) == PCC_VERIFY_PASS;
  }
  if (!ok) throw std::logic_error(std::string("plan export: the signed plan is refused: ") + v.why);
  static const char kHex[] = "0123456789abcdef";
  signer->clear();
  for (uint8_t b : sig.public_key) {
    signer->push_back(kHex[b >> 4]);
    signer->push_back(kHex[b & 15]);
  }
  return out;
}

}  // namespace

namespace {

// The samples' q through a value-only spline: periodic when the path closes, the last sample
// made the first plus whole turns of the joint angles (it is, to kPeriodicGap).
CubicSpline PathSpline(const Model& model, const PathResult& result, bool closed) {
  std::vector<double> t;
  Eigen::MatrixXd y(result.samples.size(), result.samples.front().q.size());
  for (size_t i = 0; i < result.samples.size(); ++i) {
    t.push_back(result.samples[i].t);
    y.row(i) = result.samples[i].q.transpose();
  }
  if (!closed) return CubicSpline(std::move(t), y, CubicSpline::End::kNatural, false);
  const Eigen::Index last = y.rows() - 1;
  Eigen::RowVectorXd w = Eigen::RowVectorXd::Zero(y.cols());
  for (int i = 0; i < model.n_p(); ++i) w(i) = 2.0 * M_PI * std::round((y(last, i) - y(0, i)) / (2.0 * M_PI));
  y.row(last) = y.row(0) + w;
  return CubicSpline(std::move(t), y, CubicSpline::End::kPeriodic, false);
}

}  // namespace

PlannedPath::PlannedPath(const Model& model, const TaskPath& task, VelocitySolver* solver, const PathResult& result,
                         double task_tol, bool closed)
    : model_(model), task_(task), solver_(solver), task_tol_(task_tol), spline_(PathSpline(model, result, closed)) {}

VectorXd PlannedPath::Q(double t) const {
  t = std::clamp(t, spline_.t_min(), spline_.t_max());
  VectorXd q = spline_.Value(t).cwiseMax(model_.q_min()).cwiseMin(model_.q_max());
  // converged to rounding, not only to task_tol: knots carry derivatives taken by differences
  if (solver_->Correct(task_.X(t), task_tol_, 20, &q, 1) < 0) {  // (t clamped to the samples)
    throw InputError("plan: the planned configuration at t = " + std::to_string(t) + " does not converge");
  }
  return q;
}

VectorXd PlannedPath::Slope(double t, const VectorXd& q, double dt_task) const {
  t = std::clamp(t, spline_.t_min(), spline_.t_max());
  const VectorXd slope_s = spline_.Derivative(t);
  VectorXd slope;
  pcc_sns_result_t res;
  if (solver_->Solve(q, task_.XDot(t), dt_task, &slope_s, &slope, &res) != PCC_OK || !slope.allFinite()) {
    throw InputError("plan: no path velocity at t = " + std::to_string(t));
  }
  return slope;
}

PlanExportInfo WritePlan(const std::string& path, const Model& model, const TaskPath& task,
                         VelocitySolver* solver, const PathResult& result, const ExecutionSpec& exec,
                         double task_tol, int homotopy_class, const PlanExportOptions& options) {
  if (result.status != PathStatus::kCompleted || result.samples.size() < 2) {
    throw InputError("plan: the path did not complete; no plan written");
  }
  PlanExportInfo info;
  info.dt_us = std::lround(1e6 / exec.rate_hz);
  if (info.dt_us < 1) throw InputError("execution.rate_hz: above 1 MHz");
  const int n = model.n(), m = model.m(), n_p = model.n_p();
  if (n != 2 * n_p) {
    throw InputError("plan: a kinematic-only task has no compliances to play; the runtime plays plans of "
                     "compliance-extended tasks (no plan written)");
  }
  if (n > PCC_MAX_Q || m > PCC_MAX_X) throw InputError("plan: the arm is larger than a plan holds");
  const double dt = info.dt_us * 1e-6;

  // A pass played again starts where the last ended, up to whole turns w of the joint angles
  // (nothing else, or every pass after the first would start with a jump).
  const VectorXd q0 = result.samples.front().q, q1 = result.samples.back().q;
  VectorXd winding = VectorXd::Zero(n);
  for (int i = 0; i < n_p; ++i) winding(i) = 2.0 * M_PI * std::round((q1(i) - q0(i)) / (2.0 * M_PI));
  const double gap = (q1 - q0 - winding).lpNorm<Eigen::Infinity>();
  if (exec.turns > 1 && gap > kPeriodicGap) {
    throw InputError("plan: " + std::to_string(exec.turns) + " turns need a path with q(1) = q(0), got |q(1) - q(0)| = " +
                     Num(gap) + " (the instantaneous mode has no end condition; global and multistart keep boundary: periodic)");
  }
  info.periodic = (exec.turns > 1 || options.periodic) && gap <= kPeriodicGap;
  const bool one_pass = info.periodic && !options.unroll;
  const PlannedPath planned(model, task, solver, result, task_tol, gap <= kPeriodicGap && result.samples.front().t == 0.0 &&
                                                                       result.samples.back().t == 1.0);
  const KnotMaker maker(model, task, planned, dt / exec.duration_s);

  // knots over one pass; a periodic pass ends on its first knot plus the winding
  KnotMap knots;
  for (int i = 0; i <= 16; ++i) knots.emplace(i / 16.0, maker.Make(i / 16.0));
  if (info.periodic) {
    Knot end = knots.at(0.0);
    end.q += winding;
    knots[1.0] = end;
  }
  Refine(maker, options.budget, &knots);

  pcc_time_law_t law;
  if (pcc_time_law_init(&law, exec.duration_s, exec.ramp_s, exec.turns) != PCC_OK) {
    throw InputError("plan: execution: ramp_s must lie in [0, turns x duration_s]");
  }
  info.duration_s = law.total_s;
  const int passes = one_pass ? 1 : exec.turns;

  // the plan as written, read back through the runtime's store and played by its player at
  // the ticks of the start ramp, one pass and the stop ramp; segments that miss the budget
  // there are halved and the plan encoded again
  const pcc_arm_t& arm = model.arm();
  std::vector<double> pool;
  Encoded enc;
  for (int round = 0;; ++round) {
    enc = Encoded();
    for (int j = 0; j < passes; ++j) {
      for (auto it = knots.begin(); it != knots.end(); ++it) {
        if (j > 0 && it == knots.begin()) continue;  // shared with the end of the pass before
        Knot k = it->second;
        k.q += j * winding;
        enc.s.push_back(j + it->first);
        enc.v.push_back(KnotValues(k));
        enc.knots.push_back(EncodeKnot(static_cast<long>(enc.knots.size()), enc.s.back(), enc.v.back()));
        // published when the player reaches the knot before it (a stream's pace)
        const size_t i = enc.s.size() - 1;
        enc.utimes.push_back(i < 1 ? 0 : std::llround(PlanTimeAt(law, enc.s[i - 1]) * 1e6));
      }
    }
    pcc_plan_header_t& h = enc.header;
    h.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                  std::chrono::system_clock::now().time_since_epoch()).count();
    h.format_version = PCC_PLAN_HEADER_T_FORMAT_VERSION;
    pcc_plan_header_set_arm(&h, &arm, model.arm_name().c_str());
    h.m_p = model.m_p();
    h.n_q = n;
    h.m_x = m;
    h.dt_us = info.dt_us;
    h.knot_count = static_cast<int32_t>(enc.knots.size());
    h.periodic = one_pass ? 1 : 0;
    h.s_end = passes;
    h.turns = exec.turns;
    h.pass_s = exec.duration_s;
    h.ramp_s = exec.ramp_s;
    for (int i = 0; i < n && one_pass; ++i) h.winding[i] = winding(i);
    h.duration_s = law.total_s;
    h.cost = result.cost;
    h.homotopy_class = homotopy_class;
    EncodeHeader(&enc);

    // read back
    pool.assign(enc.knots.size() * (1 + 3 * (n + m)), 0.0);
    pcc_plan_store_t st;
    pcc_plan_store_init(&st, &arm, model.arm_name().c_str(), model.m_p(), info.dt_us, pool.data(), pool.size());
    int err = pcc_plan_store_header(&st, enc.header_bytes.data(), static_cast<int>(enc.header_bytes.size()));
    for (size_t i = 0; i < enc.knots.size() && err == PCC_RT_OK; ++i) {
      err = pcc_plan_store_knot(&st, enc.knots[i].data(), static_cast<int>(enc.knots[i].size()));
    }
    if (err == PCC_RT_OK) err = pcc_plan_store_finish(&st);
    pcc_plan_player_t player;
    if (err == PCC_RT_OK) err = pcc_plan_player_init(&player, &st, 0);
    if (err != PCC_RT_OK) throw std::logic_error(std::string("plan export: the runtime refuses the plan: ") + st.why);

    const int64_t last = player.last;
    const int64_t one_pass_ticks = std::llround((exec.duration_s + exec.ramp_s) / dt);
    info.rate = RateCheck();
    info.rate.checked = std::isfinite(exec.angle_rate) || std::isfinite(exec.compliance_rate);
    PointError worst;
    std::vector<double> missed;
    info.checked_ticks = 0;
    for (int64_t k = 0; k <= last; ++k) {
      // the start ramp and a pass, then the stop ramp: every later pass repeats these knots
      if (k > one_pass_ticks && k < last - std::llround(exec.ramp_s / dt)) k = last - std::llround(exec.ramp_s / dt);
      pcc_plan_point_t p;
      if (pcc_plan_player_point(&player, k, &p) != PCC_RT_OK) throw std::logic_error("plan export: player refused a tick");
      const double pass = std::floor(p.s) - (p.s == std::floor(p.s) && p.t == 1.0 ? 1.0 : 0.0);
      const VectorXd q = Eigen::Map<const VectorXd>(p.q, n), x = Eigen::Map<const VectorXd>(p.x, m);
      const PointError pe = maker.Error(p.t, q, x, maker.Q(p.t) + std::max(pass, 0.0) * winding);
      worst.Max(pe);
      if (!pe.Within(options.budget)) missed.push_back(p.t);
      if (info.rate.checked) {
        CheckRates(model, solver, exec, q, Eigen::Map<const VectorXd>(p.x_dot, m), Eigen::Map<const VectorXd>(p.q_dot, n),
                   dt, p.tau, p.t, &info.rate);
      }
      info.checked_ticks++;
    }
    if (missed.empty()) {
      info.interp_position = worst.position;
      info.interp_compliance = worst.compliance;
      info.interp_reference = worst.reference;
      info.interp_joint = worst.joint;
      info.max_task_error = worst.task;
      break;
    }
    if (round == 4) throw InputError("plan: the knots still miss the interpolation budget at the ticks (" + worst.Worst(options.budget) + ")");
    for (double t : missed) {
      auto b = knots.upper_bound(t);
      if (b == knots.end()) b = std::prev(b);
      const auto a = std::prev(b);
      const double mid = 0.5 * (a->first + b->first);
      if (!knots.count(mid)) knots.emplace(mid, maker.Make(mid));
    }
  }
  enc.header.interp_position = info.interp_position;
  enc.header.interp_compliance = info.interp_compliance;
  enc.header.interp_joint = info.interp_joint;
  EncodeHeader(&enc);
  std::vector<uint8_t> signature;
  if (options.sign) signature = SignPlan(options.sign_seed, &enc, &info.signer);
  info.knot_count = static_cast<long>(enc.knots.size());
  info.knots_crc32 = static_cast<uint32_t>(enc.header.knots_crc32);

  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  if (!log) throw InputError(path + ": cannot create plan log");
  try {
    WriteEvent(log, PCC_CH_PLAN_HEADER, 0, enc.header_bytes);
    if (!signature.empty()) WriteEvent(log, PCC_CH_PLAN_SIGNATURE, 0, signature);
    for (size_t i = 0; i < enc.knots.size(); ++i) WriteEvent(log, PCC_CH_PLAN_KNOT, enc.utimes[i], enc.knots[i]);
  } catch (...) {
    lcm_eventlog_destroy(log);
    throw;
  }
  lcm_eventlog_destroy(log);
  struct stat sb;
  if (stat(path.c_str(), &sb) == 0) info.bytes = static_cast<long>(sb.st_size);
  return info;
}

}  // namespace pcc
