#!/bin/sh
# The test suite built with AddressSanitizer and UndefinedBehaviorSanitizer (make test-sanitize):
# configures DIR with PCC_SANITIZE=address,undefined, builds it and runs ctest there. ASan writes
# its reports to DIR/sanitizer-logs/, so that a finding in a process whose failure a test expects
# (a refused plan, a bad argument) still fails the run; UBSan (which ignores log_path when it
# runs with ASan) reports on the process's stderr and aborts it, an exit that no test expects.
#   test_sanitize.sh SRC DIR [JOBS]
# Tests left out (PCC_SANITIZE_EXCLUDE, a ctest -E regex):
#   fuzz.*            the clang libFuzzer build has ASan and UBSan of its own (make fuzz)
#   vcan.*            the QEMU guest runs the normal build's binaries (make vcan-rehearsal)
#   firmware_arm, firmware_qemu  the Cortex-M cross builds, not host programs
#   rt.tick_no_heap   interposes malloc/free, which ASan owns
#   firmware.misra    cppcheck on the sources: nothing built here runs
#   soak.*            the soak's checks (flat resident memory over a minute) are of the
#                     optimized runtime; ASan's quarantine grows the heap that LCM uses
#   cli.tutorial      docs/tutorial.md as written: its run plays 5 s in real time at 1 kHz
#                     within a 10-tick playout buffer, which the optimized build keeps; its
#                     planners, check-arm, pcc-rt and pcc-sim run instrumented in cli.optimize,
#                     cli.check_arm, sim.* and the netns runs
# and PCC_SANITIZE_SKIP (a ctest -E regex, default none) leaves out more; .ci/run uses it.
# and two pytest tests: test_tick_budgets in cli.runtime (valgrind cannot run an ASan binary,
# and the compute-time budgets are for the optimized build) and the test_12_crossings runs in
# cli.global_kinematic (40-60 s each optimized, past their 600 s limit instrumented; the same
# planner code runs in the other global tests).
# Optimized with line tables (-O2 -g1): reports name file and line. The unit-test sources are
# not instrumented (CMakeLists.txt), the libraries and programs they test are.
# The runs of pcc-rt beside pcc-sim, lcm-logplayer or the fault relay (the *_netns and fault.*
# tests) pass only when the instrumented processes keep up in real time: they run after the
# rest, one at a time, and a run that fails is repeated up to twice (ctest --repeat): on a
# shared machine a stall of the instrumented runtime (tens of ms) holds the plan until the
# supervisor's fault timeout, which says nothing about the code under test. A failure that
# comes from the code fails all three runs.
set -eu
src=$1 dir=$2 jobs=${3:-2}
exclude=${PCC_SANITIZE_EXCLUDE:-'^(fuzz\.|vcan\.|soak\.|firmware_(arm|qemu)$|rt\.tick_no_heap$|firmware\.misra$|cli\.tutorial$)'}
mkdir -p "$(dirname "$dir")"
start=$(date +%s)
if [ ! -f "$dir/build.ninja" ]; then
  cmake -S "$src" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DPCC_SANITIZE=address,undefined \
    >"$dir.configure.log" 2>&1 ||
    { cat "$dir.configure.log"; echo "test-sanitize: configuring $dir failed" >&2; exit 1; }
fi
cmake --build "$dir" -j "$jobs"
built=$(date +%s)
logs=$dir/sanitizer-logs
rm -rf "$logs"
mkdir -p "$logs"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:log_path=$logs/asan"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:abort_on_error=1"
export PYTEST_ADDOPTS="-k 'not test_tick_budgets and not test_12_crossings'"
realtime='netns$|^fault\.'
[ -z "${PCC_SANITIZE_SKIP:-}" ] || exclude="$exclude|$PCC_SANITIZE_SKIP"
rc=0
ctest --test-dir "$dir" --output-on-failure -j "$jobs" -E "$exclude|$realtime" || rc=$?
ctest --test-dir "$dir" --output-on-failure -j 1 --repeat until-pass:3 -R "$realtime" -E "$exclude" || rc=$?
end=$(date +%s)
echo "test-sanitize: build $((built - start)) s, tests $((end - built)) s"
if [ -n "$(ls -A "$logs")" ]; then
  for f in "$logs"/*; do echo "== $f"; cat "$f"; done
  echo "test-sanitize: sanitizer reports in $logs" >&2
  exit 1
fi
[ "$rc" = 0 ] || { echo "test-sanitize: ctest failed in $dir" >&2; exit "$rc"; }
