// A plan file: the input is written as a file and read by pcc_plan_file_load (LCM log reader,
// then the plan store's header and knot checks), as pcc-rt reads --plan. Invariants: a load
// that succeeds leaves a complete store of finite knots, s increasing from 0 to s_end, that
// evaluates consistently at every knot and between them, and a player that plays it from the
// first tick to past the last; a refusal leaves a one-line reason and nothing complete.
#include <unistd.h>

#include <string>

#include "fuzz_common.h"

extern "C" {
#include "pcc_plan_file.h"
}

namespace {

enum { kPoolKnots = 64 };

const std::string& Path() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/pcc_fuzz_plan_" + std::to_string(getpid()) + ".lcm";
  }();
  return path;
}

// At every knot, in the middle of every segment and past both ends, hints in and out of range.
void CheckEval(const pcc_plan_store_t& st) {
  for (int64_t i = 0; i < st.loaded; ++i) {
    const double s = pcc_plan_store_knot_at(&st, i)[0];
    pcc_fuzz::CheckEvalAt(st, s, i);
    pcc_fuzz::CheckEvalAt(st, s, i - 1);
    if (i + 1 < st.loaded) {
      const double mid = 0.5 * (s + pcc_plan_store_knot_at(&st, i + 1)[0]);
      pcc_fuzz::CheckEvalAt(st, mid, st.loaded - i);
    }
  }
  pcc_fuzz::CheckEvalAt(st, -1.0, 0);
  pcc_fuzz::CheckEvalAt(st, st.s_end + 1.0, -5);
  pcc_fuzz::CheckEvalAt(st, NAN, 0);
}

// The plan's own time law from the first tick to past the last, a few ticks in between.
void CheckPlay(pcc_plan_store_t* st) {
  pcc_plan_player_t pl;
  FUZZ_CHECK(pcc_plan_player_init(&pl, st, 0) == PCC_RT_OK);
  FUZZ_CHECK(pcc_fuzz::LastTickFits(pl));
  FUZZ_CHECK(pl.last >= 0);
  const int64_t last = pl.last;
  const int64_t past = last < INT64_MAX - 7 ? last + 7 : last;  // INT64_MAX: T overflowed to inf
  for (int64_t k : {int64_t{0}, int64_t{1}, last / 3, last / 2, last - 1, last, past}) {
    if (k >= 0) FUZZ_CHECK(pcc_fuzz::CheckPoint(&pl, k) == PCC_RT_OK);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(Path().c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);

  const pcc_rt_config_t& cfg = pcc_fuzz::Arm();
  static std::vector<double> pool(kPoolKnots * PCC_PLAN_MAX_STRIDE);
  pcc_plan_store_t st{};
  FUZZ_CHECK(pcc_plan_store_init(&st, &cfg.arm, cfg.name, cfg.tick.m_p, 1000, pool.data(), pool.size()) == PCC_RT_OK);
  const int err = pcc_plan_file_load(&st, Path().c_str());
  const size_t n = strnlen(st.why, sizeof st.why);
  FUZZ_CHECK(n < sizeof st.why && std::memchr(st.why, '\n', n) == nullptr);
  if (err == PCC_RT_OK) {
    pcc_fuzz::CheckCompleteStore(st);
    FUZZ_CHECK(st.first == 0 && !st.ring);
    CheckEval(st);
    CheckPlay(&st);
  } else {
    FUZZ_CHECK(err < 0 && !st.complete && n > 0);
  }
  std::remove(Path().c_str());
  return 0;
}
