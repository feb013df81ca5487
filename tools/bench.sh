#!/bin/sh
# make bench: speed of the model core and of the chapter-2 plans on this machine.
# Writes BUILD/bench/report.json and prints a table.
set -eu
BUILD=${1:-build}
BIN=$BUILD/bin
OUT=$BUILD/bench
mkdir -p "$OUT"
ROOT=$(cd "$(dirname "$0")/.." && pwd)

instr_per_call() { # case -> callgrind instructions per SNS step (difference of two call counts)
  for n in 0 1000; do
    valgrind --tool=callgrind --callgrind-out-file="$OUT/cg.$1.$n" "$BIN/pcc-bench-sns" --case "$1" --calls $n --quiet \
      2>/dev/null
  done
  a=$(awk '/^(summary|totals):/ {print $2; exit}' "$OUT/cg.$1.0")
  b=$(awk '/^(summary|totals):/ {print $2; exit}' "$OUT/cg.$1.1000")
  rm -f "$OUT/cg.$1.0" "$OUT/cg.$1.1000"
  echo $(( (b - a) / 1000 ))
}

random_instr() { # set -> callgrind instructions per pcc_sns_solve on the random set
  valgrind --tool=callgrind --callgrind-out-file="$OUT/cg.rand" --toggle-collect='*RunCalls*' \
    "$BIN/pcc-bench-sns-random" --calls 20000 --set "$1" 2>/dev/null
  a=$(awk '/^(summary|totals):/ {print $2; exit}' "$OUT/cg.rand")
  rm -f "$OUT/cg.rand"
  echo $(( a / 20000 ))
}

echo "SNS on random problems (2,000 per set, 5 passes):" >&2
jr=$("$BIN/pcc-bench-sns-random" --repeat 5 --json)
ir=""
for set in 5x6 9x10 6x7 3x7 5x6_actuator 9x10_actuator 9x10_actuator_vertical 9x10_scaled; do
  ir="$ir\"$set\": $(random_instr $set), "
done
echo "runtime tick by part (callgrind):" >&2
# the 2 s block plan of the runtime tests (firmware/rt/CMakeLists.txt writes its task)
"$BIN/pcc-plan" instantaneous "$BUILD/rt_fixtures/block_3r_2s.yaml" --out "$OUT/block_3r_2s.lcm" 2>/dev/null
tick=$(sh "$ROOT/tools/tick_profile.sh" "$BUILD" "$ROOT/arms/anthropomorphic_3r.yaml" "$OUT/block_3r_2s.lcm")

echo "authentication per tick (pcc-bench-auth, 100000 ticks):" >&2
ja=$("$BIN/pcc-bench-auth" --json)

echo "SNS step (total Jacobian + actuator weight + SNS), 200000 calls each:" >&2
j3=$("$BIN/pcc-bench-sns" --case 3r --calls 200000 --json)
j5=$("$BIN/pcc-bench-sns" --case 5r --calls 200000 --json)
i3=$(instr_per_call 3r)
i5=$(instr_per_call 5r)

plans=""
for t in block_3r planar_5r_particle planar_5r_general planar_5r_general_jointnorm; do
  best=""
  for k in 1 2 3; do
    "$BIN/pcc-plan" instantaneous "$ROOT/tasks/$t.yaml" --summary "$OUT/$t.json" 2>/dev/null || true
    w=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_time_s'])" "$OUT/$t.json")
    best=$(python3 -c "import sys; a=[float(x) for x in sys.argv[1:] if x]; print(min(a))" $best $w)
  done
  plans="$plans\"$t\": $best, "
done

# global planning on the crank task (sec. 4.6), periodic boundary conditions; the other tasks'
# optimizations and the roadmap from traced self-motions of the 5R general task (no chart)
global_runs=""
for run in "roadmap:crank_3r_gamma2" "roadmap:crank_3r_gamma10" "global:crank_3r_gamma2" "global:crank_3r_gamma10" \
           "multistart:crank_3r_gamma2" "multistart:crank_3r_gamma10" "roadmap:rik_3r_12crossings" \
           "global:rik_3r_12crossings" "optimize:planar_4r_particle_optimize" "optimize:planar_5r_general" \
           "instantaneous:planar_4r_particle" "optimize:planar_4r_particle" "optimize:obstacle_4r" \
           "roadmap:planar_5r_general" "global:planar_5r_general"; do
  mode=${run%%:*}
  g=${run#*:}
  extra=""
  # sec. 3.7.3: the bb-algorithm against a 1,000-start multistart on the same task
  [ "$run" = "global:rik_3r_12crossings" ] && extra="--compare-starts 1000"
  # sec. 2.6 over the traced roadmap (no chart) against a 200-start multistart
  [ "$run" = "global:planar_5r_general" ] && extra="--compare-starts 200"
  # any degree of redundancy (docs/global_planning.md): k = 3 with 64 starts, k = 1 with 16
  [ "$run" = "optimize:planar_4r_particle_optimize" ] && extra="--starts 64"
  [ "$run" = "optimize:planar_4r_particle" ] && extra="--starts 64"
  # obstacles (the free optimum of the same arm and task: planar_4r_particle_optimize)
  [ "$run" = "optimize:obstacle_4r" ] && extra="--starts 64"
  [ "$run" = "optimize:planar_5r_general" ] && extra="--starts 16"
  echo "pcc-plan $mode $g $extra" >&2
  # shellcheck disable=SC2086
  "$BIN/pcc-plan" "$mode" "$ROOT/tasks/$g.yaml" --summary "$OUT/$mode$g.json" $extra >/dev/null 2>&1 || true
  global_runs="$global_runs\"${mode}_$g\": $(python3 -c "
import json, sys
s = json.load(open(sys.argv[1]))
r = {k: s.get(k) for k in ('wall_time_s', 'cost', 'criterion', 'criterion_cost', 'starts', 'dor', 'routes',
                           'cyclic_routes', 'homotopy_classes',
                           'promising_classes', 'deformed_classes', 'global_wall_time_s', 'status',
                           'certified', 'classes_deformed', 'classes_culled_by_bound', 'best_bound_gap')}
if 'multistart' in s:
    r['multistart'] = {k: s['multistart'].get(k) for k in ('starts', 'cost', 'wall_time_s')}
print(json.dumps(r))" "$OUT/$mode$g.json"), "
done

python3 - "$OUT/report.json" "$j3" "$j5" "$i3" "$i5" "{${plans%, }}" "{${global_runs%, }}" "$jr" "{${ir%, }}" \
  "$tick" "$ja" <<'PY'
import json, sys
out, j3, j5, i3, i5, plans, glob, jr, ir, tick, ja = sys.argv[1:]
instr = json.loads(ir)
# targets on the random sets whose task is admissible: median and p99 <= 3 median
target = {"5x6": 0.8, "5x6_actuator": 0.8, "9x10": 1.5, "9x10_actuator": 1.5}
random_sets = []
for s in json.loads(jr):
    s["instructions_per_call"] = instr.get(s["set"])
    if s["set"] in target:
        s["target_median_us"] = target[s["set"]]
        s["within_target"] = bool(s["median_us"] <= target[s["set"]] and s["p99_us"] <= 3 * s["median_us"])
    random_sets.append(s)
r = {"auth_per_tick": json.loads(ja),
     "sns_random": random_sets,
     "tick_profile": tick.splitlines(),
     "sns_step": [dict(json.loads(j3), instructions_per_call=int(i3)),
                  dict(json.loads(j5), instructions_per_call=int(i5))],
     "plan_wall_time_s_best_of_3": json.loads(plans),
     "crank": json.loads(glob)}
# wall-time budgets of the global planner on this 2-core machine (the issue's acceptance)
budget = {"global_crank_3r_gamma2": 60.0, "global_crank_3r_gamma10": 180.0,
          "optimize_planar_4r_particle_optimize": 60.0, "optimize_planar_4r_particle": 60.0,
          "global_planar_5r_general": 120.0, "global_rik_3r_12crossings": 120.0}


def planner_time(v):  # the global planner's own time where a multistart ran beside it
    return v.get("global_wall_time_s") if v.get("global_wall_time_s") is not None else v.get("wall_time_s")


r["global_budget_s"] = budget
r["global_within_budget"] = {k: bool(planner_time(r["crank"].get(k, {})) is not None and
                                     planner_time(r["crank"][k]) <= b) for k, b in budget.items()}
# the certified optima (every class deformed or culled by its bound), each against the best of a
# multistart on the same task in this run (the crank's own multistart rows, the 12-crossing run's
# --compare-starts)
def multistart_cost(k):
    v = r["crank"].get(k, {})
    return v.get("multistart", {}).get("cost") if k.endswith("12crossings") else \
        r["crank"].get(k.replace("global_", "multistart_"), {}).get("cost")


certified_runs = ("global_crank_3r_gamma2", "global_crank_3r_gamma10", "global_rik_3r_12crossings")
r["global_certified"] = {k: bool(r["crank"].get(k, {}).get("certified")) for k in certified_runs}
r["global_not_above_multistart"] = {k: bool(r["crank"].get(k, {}).get("cost") is not None and multistart_cost(k) is not None
                                            and r["crank"][k]["cost"] <= multistart_cost(k) * (1 + 1e-6))
                                    for k in certified_runs}
g5 = r["crank"].get("global_planar_5r_general", {})
if g5.get("cost") is not None and g5.get("multistart", {}).get("cost") is not None:
    r["global_planar_5r_general_not_above_multistart"] = bool(g5["cost"] <= g5["multistart"]["cost"] + 1e-9)
open(out, "w").write(json.dumps(r, indent=2) + "\n")
print("SNS on random problems (J, x_dot N(0,1); 0 to 2 coordinates saturated, 0 to 4 for 3 x 7):")
print(f"  {'set':24s} {'W':14s} {'median us':>9s} {'p99 us':>7s} {'instr/call':>10s}  target")
for s in r["sns_random"]:
    t = ""
    if "target_median_us" in s:
        t = f"median <= {s['target_median_us']} us, p99 <= 3x: {'ok' if s['within_target'] else 'MISSED'}"
    print(f"  {s['set']:24s} {s['weight']:14s} {s['median_us']:9.2f} {s['p99_us']:7.2f} "
          f"{s['instructions_per_call'] or 0:10d}  {t}")
print("\n".join(r["tick_profile"]))
print("authentication per tick (docs/security.md):")
for a in r["auth_per_tick"]:
    print(f"  {a['case']:10s} {a['what']:56s} median {a['median_us']:.2f} us, p99 {a['p99_us']:.2f} us")
print("SNS step of the thesis arms (total Jacobian + actuator weight + SNS):")
for s in r["sns_step"]:
    print(f"  {s['case']}-VSA (n = {s['n']}, m = {s['m']}): median {s['median_us']:.2f} us, "
          f"p99 {s['p99_us']:.2f} us, {s['instructions_per_call']} instructions/call (callgrind)")
print("chapter-2 plans, wall time (best of 3):")
for k, v in r["plan_wall_time_s_best_of_3"].items():
    print(f"  {k:32s} {v:.3f} s")
print("global planning (crank: sec. 4.6, periodic; rik_3r_12crossings: sec. 3.7.3; optimize: any k):")
for k, v in r["crank"].items():
    extra = f", cost {v['cost']:.4f}" if v.get("cost") else ""
    if v.get("criterion") not in (None, "actuator"):
        extra += f" ({v['criterion']} criterion {v['criterion_cost']:.4f})"
    if v.get("promising_classes") is not None:
        extra += f", {v['promising_classes']} of {v['homotopy_classes']} classes promising"
    elif v.get("routes") is not None:
        extra += f", {v['routes']} routes ({v['cyclic_routes']} cyclic)"
    elif v.get("dor") is not None:
        extra += f", k = {v['dor']}, {v['starts']} starts"
    elif v.get("homotopy_classes") is not None:
        extra += f", {v['homotopy_classes']} homotopy classes"
    if v.get("multistart"):
        m = v["multistart"]
        extra += (f"; bb-algorithm {v['global_wall_time_s']:.1f} s, {v['deformed_classes']} classes deformed;"
                  f" {m['starts']}-start multistart {m['cost']:.6f} in {m['wall_time_s']:.1f} s")
    if v.get("certified") is not None:
        extra += (f"; {'certified' if v['certified'] else 'NOT certified'}: {v['classes_deformed']} classes deformed,"
                  f" {v['classes_culled_by_bound']} culled by the bound")
        if k in certified_runs:
            extra += (f", cost {'not above' if r['global_not_above_multistart'][k] else 'ABOVE'} the multistart's"
                      f" ({multistart_cost(k)})")
    if k in budget:
        extra += f" (budget {budget[k]:.0f} s: {'ok' if r['global_within_budget'][k] else 'OVER'})"
    print(f"  {k:34s} {v['status']}, {v['wall_time_s']:.3f} s{extra}")
print(f"report: {out}")
PY
