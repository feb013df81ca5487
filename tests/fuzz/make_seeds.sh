#!/bin/sh
# Writes the seed corpora of the fuzz targets into tests/fuzz/corpus/ (committed; small files):
#   plan_file   plan files made by pcc-plan and thinned to 5 knots (plan_seeds.py: every k-th
#               knot, the first and the last kept, CRCs and count rewritten): a short linear
#               path of the block task's arm with ramps, whole and cut short; the periodic
#               pass of the crank on that arm (global planner, 3 turns, 1 s ramps); the shipped
#               crank task, whose arm is another
#   task_yaml   the shipped task files and the bad-input examples
#   rt_config   the shipped arm files and the bad-input arm files
#   plan_store, runtime, can, auth: the inputs of these targets are read as a sequence of choices
#               (FuzzedDataProvider); their seeds are the merged corpus of a short fixed-seed
#               run from nothing (SEED_RUNS runs), its SEED_KEEP largest files.
# It also rewrites the plan-file regressions from the linear seed (regressions/plan_file/): its
# header's arm name, and its first knot's channel, with a newline inside.
# Usage: make_seeds.sh BUILD FUZZ_BUILD   (pcc-plan, the message types from BUILD, fuzz targets
#                                          from FUZZ_BUILD/bin)
set -eu
build=$1 fuzz=$2
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
out=$here/corpus
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

rm -rf "$out/plan_file"
mkdir -p "$out/plan_file" "$out/task_yaml" "$out/rt_config" "$here/regressions/plan_file"
export PCC_BUILD_DIR=$build
thin() { python3 "$here/plan_seeds.py" thin "$tmp/$1" "$out/plan_file/$2" 5; }
linear='s/path: {kind: block.*/path: {kind: linear, start: {position: [0.3, 0.15], compliance: [0.01, 0.1]}, end: {position: [0.302, 0.15], compliance: [0.011, 0.1]}}/'
sed -e "$linear" -e 's/execution: {duration_s: [0-9.]*,/execution: {duration_s: 0.004,/' \
  "$src/tasks/block_3r.yaml" > "$tmp/linear.yaml"
"$build/bin/pcc-plan" instantaneous "$tmp/linear.yaml" --ramp 0.002 --out "$tmp/linear.lcm" >/dev/null
thin linear.lcm linear_3r_5.lcm
head -c 1500 "$out/plan_file/linear_3r_5.lcm" > "$out/plan_file/linear_3r_5_cut.lcm"
sed -e 's/name: anthropomorphic-3r-horizontal/name: anthropomorphic-3r/' -e 's/gravity: off/gravity: [0, -1]/' \
  "$src/tasks/crank_3r_gamma2.yaml" > "$tmp/crank.yaml"
"$build/bin/pcc-plan" global "$tmp/crank.yaml" --turns 3 --ramp 1 --out "$tmp/crank.lcm" >/dev/null 2>&1
thin crank.lcm crank_3r_5.lcm
"$build/bin/pcc-plan" global "$src/tasks/crank_3r_gamma2.yaml" --out "$tmp/crank_h.lcm" >/dev/null 2>&1
thin crank_h.lcm crank_3r_horizontal_5.lcm
reg=$here/regressions/plan_file
python3 "$here/plan_seeds.py" arm-name "$out/plan_file/linear_3r_5.lcm" "$reg/arm_name_with_newline.lcm" 'anthropomorphic\n3r'
python3 "$here/plan_seeds.py" channel "$out/plan_file/linear_3r_5.lcm" "$reg/channel_with_newline.lcm" 'PCC_PLAN\nKNOT'

cp "$src"/tasks/*.yaml "$out/task_yaml/"
for f in "$src"/tests/bad_input/*.yaml; do cp "$f" "$out/task_yaml/bad_$(basename "$f")"; done
cp "$src"/arms/*.yaml "$out/rt_config/"
for f in "$src"/tests/bad_input/arm/*.yaml; do cp "$f" "$out/rt_config/bad_$(basename "$f")"; done

for t in plan_store runtime can auth; do
  rm -rf "$out/$t" "$tmp/$t"
  mkdir -p "$out/$t" "$tmp/$t"
  "$fuzz/bin/fuzz_$t" -seed=1 -runs=${SEED_RUNS:-5000} -max_len=4096 "$tmp/$t" >/dev/null 2>&1
  mkdir -p "$tmp/$t.merged"
  "$fuzz/bin/fuzz_$t" -merge=1 -max_len=4096 "$tmp/$t.merged" "$tmp/$t" >/dev/null 2>&1
  ls -S "$tmp/$t.merged" | head -n "${SEED_KEEP:-12}" | while read -r f; do cp "$tmp/$t.merged/$f" "$out/$t/"; done
done
du -sh --apparent-size "$out"/*
