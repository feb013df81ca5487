#!/bin/sh
# The fuzz targets of tests/fuzz (docs/fuzzing.md), built with clang, libFuzzer, ASan and UBSan
# in a build directory of their own.
#   run_fuzz.sh build SRC DIR           configure (once) and build DIR; 77 without clang/libFuzzer
#   run_fuzz.sh check SRC DIR TARGET    replay TARGET's regression inputs, then a bounded run from
#                                       its seed corpus (-seed=1, a fixed number of runs or
#                                       FUZZ_RUNS, fresh corpus)
#   run_fuzz.sh run SRC DIR TARGET SECONDS   fuzz TARGET for SECONDS in DIR/corpus/TARGET
#   run_fuzz.sh all SRC DIR SECONDS     build, then run every target; fails if any crashed
# Crashing inputs are written to DIR/crashes/TARGET/.
set -eu
mode=$1 src=$2 dir=$3
TARGETS="plan_file plan_store runtime can task_yaml rt_config"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
FLAGS="-timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1"

have_clang() {
  command -v clang >/dev/null 2>&1 && command -v clang++ >/dev/null 2>&1 || return 1
  probe=$(mktemp -d)
  printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' \
    > "$probe/p.cc"
  ok=0
  clang++ -fsanitize=fuzzer,address,undefined "$probe/p.cc" -o "$probe/p" >/dev/null 2>&1 || ok=1
  rm -rf "$probe"
  return $ok
}

build() {
  if ! have_clang; then
    echo "fuzz: clang with libFuzzer not installed (tools/install-deps.sh installs it): skipped"
    exit 77
  fi
  if [ ! -f "$dir/build.ninja" ]; then
    cmake -S "$src" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=clang \
      -DCMAKE_CXX_COMPILER=clang++ -DPCC_FUZZ=ON -DPCC_WERROR=OFF >"$dir.configure.log" 2>&1 ||
      { cat "$dir.configure.log"; exit 1; }
  fi
  cmake --build "$dir" --target fuzz_targets -j "${JOBS:-2}"
}

binary() {
  bin="$dir/bin/fuzz_$1"
  if [ ! -x "$bin" ]; then
    have_clang || { echo "fuzz: clang with libFuzzer not installed: skipped"; exit 77; }
    echo "fuzz: $bin missing (run_fuzz.sh build)"
    exit 1
  fi
}

check() {
  t=$1
  binary "$t"
  mkdir -p "$dir/crashes/$t"
  reg="$src/tests/fuzz/regressions/$t"
  if [ -d "$reg" ] && [ -n "$(ls -A "$reg")" ]; then
    echo "fuzz.$t: replaying $(ls "$reg" | wc -l) regression inputs"
    "$bin" $FLAGS -artifact_prefix="$dir/crashes/$t/" "$reg"/* 2>"$dir/check_$t.replay.log" ||
      { tail -40 "$dir/check_$t.replay.log"; exit 1; }
  fi
  work="$dir/check_corpus/$t"
  rm -rf "$work"
  mkdir -p "$work"
  # about 10 s each on one core of the 2-core reference machine (docs/fuzzing.md)
  case $t in
    plan_file) runs=15000 ;; plan_store) runs=150000 ;; runtime) runs=150000 ;;
    can) runs=400000 ;; task_yaml) runs=40000 ;; rt_config) runs=60000 ;; auth) runs=150000 ;; *) runs=1000000 ;;
  esac
  runs=${FUZZ_RUNS:-$runs}
  echo "fuzz.$t: $runs runs, -seed=1, from $(ls "$src/tests/fuzz/corpus/$t" | wc -l) seeds"
  if ! "$bin" $FLAGS -seed=1 -runs="$runs" -max_total_time=90 -artifact_prefix="$dir/crashes/$t/" \
      "$work" "$src/tests/fuzz/corpus/$t" >"$dir/check_$t.log" 2>&1; then
    tail -60 "$dir/check_$t.log"
    exit 1
  fi
  grep -E '^(#[0-9]+ *DONE|stat::)' "$dir/check_$t.log" || true
}

run() {
  t=$1 secs=$2
  binary "$t"
  mkdir -p "$dir/corpus/$t" "$dir/crashes/$t"
  echo "fuzz: $t for $secs s"
  "$bin" $FLAGS -max_total_time="$secs" -artifact_prefix="$dir/crashes/$t/" \
    "$dir/corpus/$t" "$src/tests/fuzz/corpus/$t" >"$dir/run_$t.log" 2>&1 || true
  grep -E '^#[0-9]+ *DONE|^stat::' "$dir/run_$t.log" || tail -30 "$dir/run_$t.log"
}

case $mode in
  build) build ;;
  check) check "$4" ;;
  run) run "$4" "$5" ;;
  all)
    build
    for t in $TARGETS; do run "$t" "$4"; done
    crashes=$(find "$dir/crashes" -type f | wc -l)
    echo "fuzz: $crashes crashing inputs in $dir/crashes"
    [ "$crashes" -eq 0 ] ;;
  *) echo "usage: run_fuzz.sh build|check|run|all SRC DIR [TARGET] [SECONDS]" >&2; exit 2 ;;
esac
