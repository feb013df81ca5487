// The plan store, the plan stream and the player on a sequence of events built from the input:
// frames (raw bytes as a header or a knot, a header of the right arm with fuzzed fields, knots
// in order with fuzzed values, knots damaged on the wire with or without a matching CRC of their
// own, frames on other channels) and, for a streamed plan, ticks of the player and its stop.
// One of the first choices makes the header's knots CRC match the knot frames, so loading can
// get past it. Three runs over the same frames:
//   file    the store fed as pcc_plan_file.c feeds it (header first, knots, finish), then its
//           evaluation at every knot and between them, and its playback;
//   stream  the stream state machine into a store of the same size (a ring never released);
//   ring    the stream into a ring of a few knots with the player playing along, releasing.
// Invariants: a complete store holds the announced count of finite knots with the CRC the
// header states (recomputed over the accepted knot bytes), s from 0 increasing to s_end, and
// evaluates consistently; when the frames have a plan file's shape the stream refuses exactly
// what the file refuses and holds the same knots; the player plays every tick the knots cover,
// and only DRY otherwise; reasons are one terminated line.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <string>

#include "fuzz_common.h"

extern "C" {
#include "pcc_plan_stream.h"
}

namespace {

enum { kPoolKnots = 48, kRingKnots = 6, kMaxEvents = 240 };

enum Kind { kFrame, kTicks, kStop };

struct Event {
  Kind kind;
  const char* channel;
  std::vector<uint8_t> bytes;
  int64_t ticks;
};

double Value(FuzzedDataProvider& in, double planned) {
  static const double special[] = {0.0, 1.0, -1.0, 1e-300, 1e300, INFINITY, -INFINITY, NAN};
  switch (in.ConsumeIntegralInRange(0, 3)) {
    case 0: return planned;
    case 1: return special[in.ConsumeIntegralInRange<size_t>(0, std::size(special) - 1)];
    case 2: return planned + in.ConsumeFloatingPointInRange(-1.0, 1.0);
    default: return in.ConsumeFloatingPoint<double>();
  }
}

// The base plan: five knots, a periodic swing or a turn of the first joint, with or without
// ramps.
pcc_fuzz::PlanShape Shape(FuzzedDataProvider& in) {
  pcc_fuzz::PlanShape p;
  p.periodic = in.ConsumeBool();
  p.knots = 5;
  p.pass_s = 0.004;
  p.turns = p.periodic ? in.ConsumeIntegralInRange(1, 3) : 1;
  p.ramp_s = in.ConsumeBool() ? 0.002 : 0.0;
  p.speed = p.periodic ? 0.0 : 0.5;
  p.swing = p.periodic ? 0.01 : 0.0;
  return p;
}

// A header from the base with fuzzed fields.
pcc_plan_header_t FuzzedHeader(FuzzedDataProvider& in, const pcc_fuzz::PlanShape& shape) {
  pcc_plan_header_t h = pcc_fuzz::Header(shape);
  switch (in.ConsumeIntegralInRange(0, 3)) {  // the base's count half the time
    case 0: h.knot_count = in.ConsumeIntegralInRange<int32_t>(-1, kPoolKnots + 2); break;
    case 1: h.knot_count = in.ConsumeIntegral<int32_t>(); break;
    default: break;
  }
  const bool timing_kept = in.ConsumeBool();  // duration_s follows turns, pass and ramp
  for (int field = in.ConsumeIntegralInRange(0, 4); field > 0; --field) {
    switch (in.ConsumeIntegralInRange(0, 11)) {
      case 0: h.dt_us = in.ConsumeIntegral<int64_t>(); break;
      case 1: h.n_q = in.ConsumeIntegralInRange(-1, 17); break;
      case 2: h.format_version = in.ConsumeIntegral<int32_t>(); break;
      case 3: h.periodic = in.ConsumeIntegral<int8_t>(); break;
      case 4: h.s_end = Value(in, h.s_end); break;
      case 5: h.turns = in.ConsumeIntegralInRange(-1, 5); break;
      case 6: h.pass_s = Value(in, h.pass_s); break;
      case 7: h.ramp_s = Value(in, h.ramp_s); break;
      case 8: h.winding[in.ConsumeIntegralInRange(0, 15)] = Value(in, 0.0); break;
      case 9: h.duration_s = Value(in, h.duration_s); break;
      case 10: h.cost = Value(in, h.cost); break;
      default: h.interp_joint = Value(in, h.interp_joint); break;
    }
  }
  if (timing_kept) h.duration_s = h.turns * h.pass_s + h.ramp_s;
  return h;
}

// The next knot of the plan the last header announces, one value or s fuzzed at times.
std::vector<uint8_t> FuzzedKnot(FuzzedDataProvider& in, const pcc_fuzz::PlanShape& shape,
                                const pcc_plan_header_t& h, int64_t index) {
  const int64_t count = h.knot_count >= 2 ? h.knot_count : shape.knots;
  const double s_end = std::isfinite(h.s_end) && h.s_end > 0.0 && h.s_end < 1e9 ? h.s_end : 1.0;
  double s = pcc_fuzz::KnotS(index, count, s_end);
  std::vector<double> v = pcc_fuzz::KnotValues(shape, shape.periodic ? s / s_end : s);
  if (in.ConsumeIntegralInRange(0, 15) == 0) index = in.ConsumeIntegral<int64_t>();
  if (in.ConsumeIntegralInRange(0, 7) == 0) s = Value(in, s);
  if (in.ConsumeIntegralInRange(0, 3) == 0) {
    const size_t i = in.ConsumeIntegralInRange<size_t>(0, v.size() - 1);
    v[i] = Value(in, v[i]);
  }
  return pcc_fuzz::EncodeKnot(index, s, v);
}

// A knot's wire bytes changed after encoding: a byte, the length, or n_v; with or without its
// own CRC recomputed, so each of the decoder's checks is reached.
std::vector<uint8_t> DamagedKnot(FuzzedDataProvider& in, std::vector<uint8_t> b) {
  switch (in.ConsumeIntegralInRange(0, 3)) {
    case 0: b[in.ConsumeIntegralInRange<size_t>(0, b.size() - 1)] ^= in.ConsumeIntegralInRange<uint8_t>(1, 255); break;
    case 1: b.resize(in.ConsumeIntegralInRange<size_t>(0, b.size() + 16), 0); break;
    case 2: {
      const uint16_t n_v = in.ConsumeIntegral<uint16_t>();
      b[24] = static_cast<uint8_t>(n_v >> 8);
      b[25] = static_cast<uint8_t>(n_v);
      break;
    }
    default: {  // the index field (bytes 8..15), big-endian
      const int64_t index = in.ConsumeIntegral<int64_t>();
      for (int i = 0; i < 8; ++i) b[8 + i] = static_cast<uint8_t>(static_cast<uint64_t>(index) >> (56 - 8 * i));
      break;
    }
  }
  if (in.ConsumeBool()) pcc_fuzz::SetKnotCrc(&b);
  return b;
}

std::vector<Event> Events(FuzzedDataProvider& in, const pcc_fuzz::PlanShape& shape) {
  std::vector<Event> ev;
  pcc_plan_header_t h = pcc_fuzz::Header(shape);
  int64_t next_index = 0;
  while (in.remaining_bytes() > 0 && ev.size() < kMaxEvents) {
    switch (in.ConsumeIntegralInRange(0, 8)) {
      case 0:
        ev.push_back({kFrame, PCC_CH_PLAN_HEADER, in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(0, 400)), 0});
        break;
      case 1:
        ev.push_back({kFrame, PCC_CH_PLAN_KNOT, in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(0, 700)), 0});
        break;
      case 2:
        h = FuzzedHeader(in, shape);
        ev.push_back({kFrame, PCC_CH_PLAN_HEADER, pcc_fuzz::EncodeHeader(h), 0});
        next_index = 0;
        break;
      case 3:
      case 4:
        ev.push_back({kFrame, PCC_CH_PLAN_KNOT, FuzzedKnot(in, shape, h, next_index++), 0});
        break;
      case 5:
        ev.push_back({kFrame, PCC_CH_PLAN_KNOT, DamagedKnot(in, FuzzedKnot(in, shape, h, next_index++)), 0});
        break;
      case 6:
        ev.push_back({kTicks, nullptr, {}, in.ConsumeIntegralInRange<int64_t>(0, 12)});
        break;
      case 7:
        ev.push_back({kStop, nullptr, {}, 0});
        break;
      default:
        ev.push_back({kFrame, "PCC_OTHER", in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(0, 64)), 0});
        break;
    }
  }
  return ev;
}

bool IsKnot(const Event& e) { return e.kind == kFrame && std::strcmp(e.channel, PCC_CH_PLAN_KNOT) == 0; }
bool IsHeader(const Event& e) { return e.kind == kFrame && std::strcmp(e.channel, PCC_CH_PLAN_HEADER) == 0; }

// The CRC of the knot frames, as the store chains it, written into every decodable header.
void FixCrc(std::vector<Event>* ev) {
  uint32_t crc = 0;
  for (const Event& e : *ev) {
    if (IsKnot(e)) crc = pcc_crc32_update(crc, e.bytes.data(), e.bytes.size());
  }
  for (Event& e : *ev) {
    pcc_plan_header_t h;
    if (!IsHeader(e) || pcc_plan_header_t_decode(e.bytes.data(), 0, static_cast<int>(e.bytes.size()), &h) < 0) {
      continue;
    }
    h.knots_crc32 = static_cast<int32_t>(crc);
    e.bytes = pcc_fuzz::EncodeHeader(h);
  }
}

void CheckWhy(const char* why, size_t cap) {
  const size_t n = strnlen(why, cap);
  FUZZ_CHECK(n < cap);
  FUZZ_CHECK(std::memchr(why, '\n', n) == nullptr);
}

const void* Bytes(const Event& e) {
  static const uint8_t dummy = 0;
  return e.bytes.empty() ? &dummy : e.bytes.data();
}

// The store fed as pcc_plan_file.c feeds it: header first, knots after, then finish.
int LoadAsFile(pcc_plan_store_t* st, const std::vector<Event>& ev, uint32_t* crc_of_accepted, int64_t* frames) {
  int err = PCC_RT_OK;
  *crc_of_accepted = 0;
  *frames = 0;
  for (const Event& e : ev) {
    if (e.kind != kFrame) continue;
    const int len = static_cast<int>(e.bytes.size());
    if (*frames == 0 && IsHeader(e)) {
      err = pcc_plan_store_header(st, Bytes(e), len);
    } else if (*frames > 0 && IsKnot(e)) {
      err = pcc_plan_store_knot(st, Bytes(e), len);
      if (err == PCC_RT_OK) *crc_of_accepted = pcc_crc32_update(*crc_of_accepted, Bytes(e), e.bytes.size());
    } else {
      err = PCC_RT_ERR_DECODE;
    }
    ++*frames;
    if (err != PCC_RT_OK) return err;
  }
  return *frames == 0 ? PCC_RT_ERR_TRUNCATED : pcc_plan_store_finish(st);
}

bool FileShaped(const std::vector<Event>& ev) {
  int64_t frames = 0;
  for (const Event& e : ev) {
    if (e.kind != kFrame) continue;
    if (frames++ == 0 ? !IsHeader(e) : !IsKnot(e)) return false;
  }
  return frames > 0;
}

// The complete store at every knot and between them, then played by its own time law.
void CheckFile(pcc_plan_store_t* st) {
  pcc_fuzz::CheckCompleteStore(*st);
  for (int64_t i = 0; i < st->loaded; ++i) {
    const double s = pcc_plan_store_knot_at(st, i)[0];
    pcc_fuzz::CheckEvalAt(*st, s, i + 1);
    if (i + 1 < st->loaded) pcc_fuzz::CheckEvalAt(*st, 0.5 * (s + pcc_plan_store_knot_at(st, i + 1)[0]), 0);
  }
  pcc_plan_player_t pl;
  FUZZ_CHECK(pcc_plan_player_init(&pl, st, 0) == PCC_RT_OK);
  FUZZ_CHECK(pcc_fuzz::LastTickFits(pl));
  FUZZ_CHECK(pl.last >= 0);
  const int64_t past = pl.last < INT64_MAX ? pl.last + 1 : pl.last;  // INT64_MAX: T overflowed to inf
  for (int64_t k : {int64_t{0}, pl.last / 2, pl.last, past}) FUZZ_CHECK(pcc_fuzz::CheckPoint(&pl, k) == PCC_RT_OK);
}

struct Stream {
  std::vector<double> pool;
  pcc_plan_store_t store{};
  pcc_plan_stream_t ps{};
  pcc_plan_player_t player{};
  bool playing = false;
  int64_t k = 0;

  Stream(int knots) : pool(static_cast<size_t>(knots) * (1 + pcc_fuzz::KnotValueCount()), 0.0) {
    const pcc_rt_config_t& cfg = pcc_fuzz::Arm();
    FUZZ_CHECK(pcc_plan_store_init(&store, &cfg.arm, cfg.name, cfg.tick.m_p, 1000, pool.data(), pool.size()) == PCC_RT_OK);
    FUZZ_CHECK(pcc_plan_stream_init(&ps, &store) == PCC_RT_OK && store.ring);
  }

  int Frame(const Event& e) {
    const int state = pcc_plan_stream_frame(&ps, e.channel, Bytes(e), static_cast<int>(e.bytes.size()));
    FUZZ_CHECK(state >= PCC_STREAM_WAIT_HEADER && state <= PCC_STREAM_FAILED && state == ps.state);
    FUZZ_CHECK((state == PCC_STREAM_WAIT_HEADER) == !store.have_header || state == PCC_STREAM_FAILED);
    if (store.have_header) pcc_fuzz::CheckKnots(store);
    return state;
  }

  // The player starts once the header came: the plan's own turns, or those asked for if the
  // plan takes them.
  void Start(int64_t turns) {
    if (playing || !store.have_header) return;
    if (pcc_plan_player_init(&player, &store, turns) != PCC_RT_OK) {
      FUZZ_CHECK(turns != 0);
      FUZZ_CHECK(pcc_plan_player_init(&player, &store, 0) == PCC_RT_OK);
    }
    FUZZ_CHECK(player.last >= 0 && pcc_fuzz::LastTickFits(player));
    playing = true;
  }

  void Play(int64_t ticks) {
    if (!playing) return;
    for (int64_t i = 0; i < ticks; ++i) {
      if (pcc_fuzz::CheckPoint(&player, k) != PCC_RT_OK) return;  // dry: wait for knots
      pcc_fuzz::CheckKnots(store);
      ++k;
    }
  }

  void Stop() {
    if (!playing) return;
    const int64_t before = player.last;
    const int64_t last = pcc_plan_player_stop(&player, k);
    FUZZ_CHECK(pcc_fuzz::LastTickFits(player));
    FUZZ_CHECK(last == player.last && last >= 0 && last <= before);
    if (!store.periodic) FUZZ_CHECK(last == before);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const pcc_fuzz::PlanShape shape = Shape(in);
  const bool fix_crc = in.ConsumeBool();
  const int64_t turns = in.ConsumeIntegralInRange(-1, 3);  // for the ring's player: -1 forever
  const int64_t timeout_ms = in.ConsumeIntegralInRange<int64_t>(0, 100000);
  std::vector<Event> ev = Events(in, shape);
  if (fix_crc) FixCrc(&ev);

  const pcc_rt_config_t& cfg = pcc_fuzz::Arm();
  static std::vector<double> pool;
  pool.assign(static_cast<size_t>(kPoolKnots) * (1 + pcc_fuzz::KnotValueCount()), 0.0);
  pcc_plan_store_t file{};
  FUZZ_CHECK(pcc_plan_store_init(&file, &cfg.arm, cfg.name, cfg.tick.m_p, 1000, pool.data(), pool.size()) == PCC_RT_OK);
  uint32_t crc_of_accepted = 0;
  int64_t file_frames = 0;
  const int file_err = LoadAsFile(&file, ev, &crc_of_accepted, &file_frames);
  CheckWhy(file.why, sizeof file.why);
  if (file_err == PCC_RT_OK) {
    CheckFile(&file);
    const Event& first = *std::find_if(ev.begin(), ev.end(), [](const Event& e) { return e.kind == kFrame; });
    pcc_plan_header_t h;
    FUZZ_CHECK(pcc_plan_header_t_decode(first.bytes.data(), 0, static_cast<int>(first.bytes.size()), &h) >= 0);
    FUZZ_CHECK(static_cast<uint32_t>(h.knots_crc32) == crc_of_accepted);
    FUZZ_CHECK(h.knot_count == file.knot_count && file.knot_count == file_frames - 1);
  } else {
    FUZZ_CHECK(file_err < 0 && !file.complete);
  }

  Stream same(kPoolKnots);
  int state = same.ps.state;
  for (const Event& e : ev) {
    if (e.kind == kFrame) state = same.Frame(e);
  }
  const int timeout_err = pcc_plan_stream_timeout(&same.ps, timeout_ms);
  CheckWhy(same.ps.why, sizeof same.ps.why);
  CheckWhy(same.store.why, sizeof same.store.why);
  if (state == PCC_STREAM_COMPLETE) {
    FUZZ_CHECK(timeout_err == PCC_RT_OK);
    pcc_fuzz::CheckCompleteStore(same.store);
  } else {
    FUZZ_CHECK(timeout_err < 0 && same.ps.state == PCC_STREAM_FAILED && !same.store.complete);
  }
  if (FileShaped(ev)) {
    const pcc_plan_store_t& st = same.store;
    // a truncated plan: the file says TRUNCATED at its end, the stream at its timeout; more
    // knots than announced: the file refuses them, the stream ends at the last announced one;
    // more knots than the pool: the file refuses the header, the ring fills up
    const bool extra = st.have_header && file_frames - 1 > st.knot_count;
    const bool over = st.have_header && !st.periodic && st.knot_count > st.capacity;
    if (extra || over) {
      FUZZ_CHECK(file_err != PCC_RT_OK);
    } else {
      FUZZ_CHECK((file_err == PCC_RT_OK) == (state == PCC_STREAM_COMPLETE));
      if (file_err != PCC_RT_OK) FUZZ_CHECK(file_err == same.ps.err);
    }
    if (file_err == PCC_RT_OK) {
      FUZZ_CHECK(std::memcmp(pool.data(), same.pool.data(), pool.size() * sizeof(double)) == 0);
    }
  }

  Stream ring(kRingKnots);
  for (const Event& e : ev) {
    if (e.kind == kFrame) {
      ring.Frame(e);
      ring.Start(turns);
    } else if (e.kind == kTicks) {
      ring.Play(e.ticks);
    } else {
      ring.Stop();
    }
  }
  CheckWhy(ring.ps.why, sizeof ring.ps.why);
  if (ring.ps.state == PCC_STREAM_COMPLETE) {
    pcc_fuzz::CheckCompleteStore(ring.store);
    if (ring.playing && ring.player.last < INT64_MAX) FUZZ_CHECK(pcc_fuzz::CheckPoint(&ring.player, ring.player.last) == PCC_RT_OK);
  }
  return 0;
}
