// The LCM messages the runtime accepts: frames on PCC_JOINT_STATE and PCC_TASK_OFFSET (raw
// bytes, or messages with fuzzed fields) and on other channels, handed to pcc_runtime_deliver
// through a transport's poll, between ticks of fuzzed length. The runtime plays, chosen by the
// first byte, one of three small plans for the shipped 3R arm: a whole one built at init, a
// periodic one played for a fuzzed number of turns or without end until stopped, or one
// streamed into a ring of a few knots while it plays (knots arrive between ticks, the runtime
// holds while it runs dry). Invariants, checked on every command sent: finite, inside the
// actuator range, within the rate limit of the command before it; the supervisor state is one
// of the four and RUN only after an accepted joint state; the plan index stays within the
// player's ticks; a plan that arrived whole never runs dry.
#include <fuzzer/FuzzedDataProvider.h>

#include <deque>
#include <string>

#include "fuzz_common.h"

extern "C" {
#include "pcc_actuator_cmd_t.h"
#include "pcc_joint_state_t.h"
#include "pcc_plan_stream.h"
#include "pcc_runtime.h"
#include "pcc_task_offset_t.h"
}

namespace {

struct Frame {
  std::string channel;
  std::vector<uint8_t> bytes;
};

struct Link {
  std::deque<Frame> inbox;  // delivered by the next poll
  const pcc_tick_cfg_t* tick = nullptr;
  int n_q = 0;
  int64_t dt_us = 1000;
  bool have_last = false;
  double last_phi[PCC_MAX_Q] = {0};
  int64_t commands = 0;
};

int Poll(void* ctx, pcc_transport_deliver_fn deliver, void* user) {
  Link* l = static_cast<Link*>(ctx);
  int n = 0;
  while (!l->inbox.empty() && n < PCC_TRANSPORT_MAX_POLL) {
    const Frame& f = l->inbox.front();
    const uint8_t dummy = 0;
    deliver(user, f.channel.c_str(), f.bytes.empty() ? &dummy : f.bytes.data(), static_cast<int>(f.bytes.size()));
    l->inbox.pop_front();
    n++;
  }
  return n;
}

int Send(void* ctx, const char* channel, const void* buf, int len) {
  Link* l = static_cast<Link*>(ctx);
  FUZZ_CHECK(len > 0 && len <= PCC_TRANSPORT_MAX_FRAME);
  if (std::strcmp(channel, PCC_CH_ACTUATOR_CMD) != 0) return PCC_RT_OK;
  pcc_actuator_cmd_t c;
  FUZZ_CHECK(pcc_actuator_cmd_t_decode(buf, 0, len, &c) >= 0);
  FUZZ_CHECK(c.n_q == l->n_q);
  FUZZ_CHECK(c.state >= PCC_SUP_INIT && c.state <= PCC_SUP_FAULT);
  const double dt = static_cast<double>(l->dt_us) * 1e-6;
  for (int i = 0; i < l->n_q; ++i) {
    FUZZ_CHECK(std::isfinite(c.phi[i]) && std::isfinite(c.q_ref[i]));
    FUZZ_CHECK(c.phi[i] >= l->tick->phi_min[i] && c.phi[i] <= l->tick->phi_max[i]);
    if (l->have_last) {
      const double step = std::fabs(c.phi[i] - l->last_phi[i]);
      FUZZ_CHECK(step <= l->tick->phi_rate[i] * dt * (1 + 1e-9) + 1e-12);
    }
    l->last_phi[i] = c.phi[i];
  }
  l->have_last = true;
  l->commands++;
  return PCC_RT_OK;
}

void Close(void*) {}
int Open(void*, const char*) { return PCC_RT_OK; }

const pcc_transport_ops_t kOps = {"fuzz", Open, Poll, Send, Close};

double Value(FuzzedDataProvider& in, double near) {
  static const double special[] = {0.0, 1e-300, 1e300, -1e300, INFINITY, -INFINITY, NAN, 10.0, -10.0};
  switch (in.ConsumeIntegralInRange(0, 3)) {
    case 0: return near;
    case 1: return special[in.ConsumeIntegralInRange<size_t>(0, std::size(special) - 1)];
    case 2: return near + in.ConsumeFloatingPointInRange(-0.5, 0.5);
    default: return in.ConsumeFloatingPoint<double>();
  }
}

enum PlanKind { kWhole, kPeriodic, kStreamed };
enum { kPoolKnots = 16, kRingKnots = 5 };

pcc_fuzz::PlanShape Shape(PlanKind kind) {
  pcc_fuzz::PlanShape p;
  if (kind == kWhole) {  // the first joint turning at 0.5 rad/s for 40 ms
    p.knots = 9;
    p.pass_s = 0.04;
    p.speed = 0.5;
  } else if (kind == kPeriodic) {  // a swing of 0.01 rad, 20 ms a pass, 10 ms ramps
    p.knots = 6;
    p.periodic = true;
    p.pass_s = 0.02;
    p.ramp_s = 0.01;
    p.turns = 2;
    p.swing = 0.01;
  } else {  // 60 ms, more knots than the ring holds
    p.knots = 12;
    p.pass_s = 0.06;
    p.speed = 0.5;
  }
  return p;
}

// The encoded plans, made once.
const std::vector<std::vector<uint8_t>>& Frames(PlanKind kind) {
  static const std::vector<std::vector<uint8_t>> frames[3] = {
      pcc_fuzz::MakePlan(Shape(kWhole)), pcc_fuzz::MakePlan(Shape(kPeriodic)), pcc_fuzz::MakePlan(Shape(kStreamed))};
  return frames[kind];
}

void InitStore(pcc_plan_store_t* st, std::vector<double>* pool, int knots) {
  const pcc_rt_config_t& cfg = pcc_fuzz::Arm();
  pool->assign(static_cast<size_t>(knots) * (1 + pcc_fuzz::KnotValueCount()), 0.0);  // `knots` exactly
  if (pcc_plan_store_init(st, &cfg.arm, cfg.name, cfg.tick.m_p, 1000, pool->data(), pool->size()) != PCC_RT_OK) std::abort();
}

// A whole plan, loaded once: playing it does not change the store.
pcc_plan_store_t* WholePlan(PlanKind kind) {
  static std::vector<double> pools[2];
  static pcc_plan_store_t stores[2];
  static bool loaded[2];
  if (!loaded[kind]) {
    pcc_plan_store_t* st = &stores[kind];
    InitStore(st, &pools[kind], kPoolKnots);
    const auto& f = Frames(kind);
    int err = pcc_plan_store_header(st, f[0].data(), static_cast<int>(f[0].size()));
    for (size_t i = 1; i < f.size() && err == PCC_RT_OK; ++i) {
      err = pcc_plan_store_knot(st, f[i].data(), static_cast<int>(f[i].size()));
    }
    if (err == PCC_RT_OK) err = pcc_plan_store_finish(st);
    if (err != PCC_RT_OK) {
      std::fprintf(stderr, "fuzz init: %s\n", st->why);
      std::abort();
    }
    loaded[kind] = true;
  }
  return &stores[kind];
}

// The streamed plan: a fresh ring, fed as a stream would feed it.
struct Streamed {
  std::vector<double> pool;
  pcc_plan_store_t store{};
  pcc_plan_stream_t ps{};
  size_t next = 0;  // the next frame of the plan to deliver

  void Start() {
    InitStore(&store, &pool, kRingKnots);
    if (pcc_plan_stream_init(&ps, &store) != PCC_RT_OK) std::abort();
    next = 0;
    for (int i = 0; i < 3; ++i) Feed();  // the header and the first segment
    if (ps.state != PCC_STREAM_LOADING) std::abort();
  }

  // The next knot, when the ring has room for it (a sender that waits).
  void Feed() {
    const auto& f = Frames(kStreamed);
    if (next >= f.size() || (store.have_header && store.loaded - store.first >= store.capacity)) return;
    const int state = pcc_plan_stream_frame(&ps, next == 0 ? PCC_CH_PLAN_HEADER : PCC_CH_PLAN_KNOT, f[next].data(),
                                            static_cast<int>(f[next].size()));
    FUZZ_CHECK(state == PCC_STREAM_LOADING || state == PCC_STREAM_COMPLETE);
    next++;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const pcc_rt_config_t& cfg = pcc_fuzz::Arm();
  const PlanKind kind = static_cast<PlanKind>(in.ConsumeIntegralInRange(0, 2));
  static Streamed streamed;
  pcc_plan_store_t* store = nullptr;
  if (kind == kStreamed) {
    streamed.Start();
    store = &streamed.store;
  } else {
    store = WholePlan(kind);
  }
  const pcc_plan_store_t& plan = *store;
  // a periodic plan: its own turns, 1 or 3, or without end
  static const int64_t kTurns[] = {0, 1, 3, PCC_TIME_LAW_FOREVER};
  const int64_t turns = kind == kPeriodic ? kTurns[in.ConsumeIntegralInRange(0, 3)] : 0;
  static pcc_plan_player_t player;
  FUZZ_CHECK(pcc_plan_player_init(&player, store, turns) == PCC_RT_OK);
  pcc_tick_cfg_t tick = cfg.tick;
  tick.feedforward = static_cast<pcc_tick_ff_t>(in.ConsumeIntegralInRange(0, 2));
  tick.min_compliance = in.ConsumeBool();
  pcc_sup_cfg_t sup = {in.ConsumeIntegralInRange(1, 5), in.ConsumeIntegralInRange(1, 5), in.ConsumeIntegralInRange(1, 60)};
  Link link;
  link.tick = &tick;
  link.n_q = plan.n_q;
  static pcc_runtime_t rt;  // large: not on the stack
  FUZZ_CHECK(pcc_runtime_init(&rt, &player, &tick, &sup, &kOps, &link) == PCC_RT_OK);
  if (kind == kStreamed) rt.lead_ticks = in.ConsumeIntegralInRange(0, 20);

  int64_t seq = 0, offset_seq = 0;
  int64_t accepted_before = 0;
  for (int ops = 0; in.remaining_bytes() > 0 && ops < 400; ++ops) {
    switch (in.ConsumeIntegralInRange(0, 8)) {
      case 0:
        link.inbox.push_back({PCC_CH_JOINT_STATE, in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(0, 600))});
        break;
      case 1:
        link.inbox.push_back({PCC_CH_TASK_OFFSET, in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(0, 120))});
        break;
      case 2:
      case 3: {  // a joint state near the last command (a plant that follows), fields fuzzed
        pcc_joint_state_t s{};
        s.seq = in.ConsumeIntegralInRange(0, 7) == 0 ? in.ConsumeIntegral<int64_t>() : ++seq;
        s.utime = static_cast<int64_t>(1000u * static_cast<uint64_t>(s.seq));
        s.n_q = in.ConsumeIntegralInRange(0, 15) == 0 ? in.ConsumeIntegral<int32_t>() : plan.n_q;
        const int n = plan.n_q;
        for (int i = 0; i < n; ++i) {
          s.q[i] = rt.tick.q_cmd[i];
          s.phi[i] = rt.tick.phi_cmd[i];
        }
        for (int k = in.ConsumeIntegralInRange(0, 3); k > 0; --k) {
          double* arrays[] = {s.q, s.q_dot, s.phi, s.tau};
          const int sizes[] = {16, 16, 16, 8};
          const int a = in.ConsumeIntegralInRange(0, 3);
          const int i = in.ConsumeIntegralInRange(0, sizes[a] - 1);
          arrays[a][i] = Value(in, arrays[a][i]);
        }
        pcc_joint_state_t copy = s;
        std::vector<uint8_t> b(static_cast<size_t>(pcc_joint_state_t_encoded_size(&copy)));
        FUZZ_CHECK(pcc_joint_state_t_encode(b.data(), 0, static_cast<int>(b.size()), &copy) > 0);
        link.inbox.push_back({PCC_CH_JOINT_STATE, b});
        break;
      }
      case 4: {  // a task offset, fields fuzzed
        pcc_task_offset_t o{};
        o.seq = in.ConsumeIntegralInRange(0, 7) == 0 ? in.ConsumeIntegral<int64_t>() : ++offset_seq;
        const int pick = in.ConsumeIntegralInRange(0, 7);
        o.n_x = pick == 0 ? 0 : pick == 1 ? in.ConsumeIntegral<int32_t>() : plan.m_x;
        for (int k = in.ConsumeIntegralInRange(0, 3); k > 0; --k) {
          const int i = in.ConsumeIntegralInRange(0, 8);
          o.dx[i] = Value(in, 0.0);
        }
        std::vector<uint8_t> b(static_cast<size_t>(pcc_task_offset_t_encoded_size(&o)));
        FUZZ_CHECK(pcc_task_offset_t_encode(b.data(), 0, static_cast<int>(b.size()), &o) > 0);
        link.inbox.push_back({PCC_CH_TASK_OFFSET, b});
        break;
      }
      case 5:
        link.inbox.push_back({in.ConsumeBool() ? "PCC_ACTUATOR_CMD" : "", in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(0, 64))});
        break;
      case 6:  // the next knots of a streamed plan; the end of a plan without one
        if (kind == kStreamed) {
          for (int n = in.ConsumeIntegralInRange(1, 3); n > 0; --n) streamed.Feed();
        } else if (kind == kPeriodic) {
          FUZZ_CHECK(pcc_plan_player_stop(&player, rt.plan_index) >= rt.plan_index);
        }
        break;
      default: {
        link.dt_us = in.ConsumeIntegralInRange(0, 7) == 0 ? in.ConsumeIntegralInRange<int64_t>(1, 100000) : 1000;
        const bool whole = plan.complete;
        const int64_t dry_before = rt.dry_ticks;
        const int state = pcc_runtime_process(&rt, link.dt_us);
        FUZZ_CHECK(state >= PCC_SUP_INIT && state <= PCC_SUP_FAULT);
        if (state == PCC_SUP_RUN) FUZZ_CHECK(rt.states_received > 0);
        FUZZ_CHECK(rt.states_received >= accepted_before);
        accepted_before = rt.states_received;
        FUZZ_CHECK(rt.plan_index >= 0 && rt.plan_index <= player.last);
        FUZZ_CHECK(rt.cur.index == rt.plan_index);
        if (whole) FUZZ_CHECK(rt.dry_ticks == dry_before);
        for (int i = 0; i < plan.n_q; ++i) FUZZ_CHECK(std::isfinite(rt.tick.q_cmd[i]));
        break;
      }
    }
    while (link.inbox.size() > 64) link.inbox.pop_front();
  }
  return 0;
}
