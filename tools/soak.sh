#!/bin/sh
# Soak (make soak; a 60 s run in make test): the runtime plays one periodic turn of the crank
# plan (sec. 4.6, 2 s ramps) without end, pcc-rt --turns forever against pcc-sim over LCM inside a
# private network namespace, for SECONDS of wall time; then SIGINT, and the runtime ends at rest
# where a pass ends. Every second the runtime's resident and locked memory is read from
# /proc/PID/status. OUT/report.json holds the run's figures and checks (docs/runtime.md, soak):
#   memory flat    VmRSS after the first 10 s never above its value at 10 s
#   ended at rest  state RUN at the last tick of the stopped plan, after a whole number of passes
#   task error     the runtime's largest task error while playing <= 1e-9 (its plan: <= 1e-9 m)
#   commands       no tick with an actuator on a rate or position limit (clamped_ticks 0)
# and counts what it cannot bound on a shared machine: deadline misses, late wake-ups, page
# faults. cyclictest (rt-tests) runs beside it for the same time, at the same priority and
# period, for the machine's own wake-up latency. Exit 0 when every check holds, 1 otherwise.
# usage: soak.sh BUILD [SECONDS [OUT]]    (default 600 s, BUILD/soak)
set -eu
[ "${PCC_IN_NETNS:-}" = 1 ] || exec sh "$(dirname "$0")/netns_run.sh" sh "$0" "$@"
BUILD=$(cd "$1" && pwd)
SECONDS_WALL=${2:-600}
OUT=${3:-$BUILD/soak}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
bin=$BUILD/bin
url='udpm://239.255.76.67:7667?ttl=0'
rt_pid= sim_pid= ct_pid=
cleanup() { for p in $rt_pid $sim_pid $ct_pid; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT
rm -f "$OUT/report.json"

plan=$OUT/crank_turn.lcm
"$bin/pcc-plan" global "$ROOT/tasks/crank_3r_gamma2.yaml" --ramp 2 --out "$plan" 2>"$OUT/plan.log" ||
  { cat "$OUT/plan.log" >&2; exit 1; }
rtprio= ctprio=
if chrt -f 20 true 2>/dev/null; then rtprio="--rt-priority 20" ctprio="-p 20"; fi
rm -f "$OUT/cyclictest.txt"
if command -v cyclictest >/dev/null 2>&1; then
  # shellcheck disable=SC2086
  cyclictest -q -m $ctprio -i 1000 -D "$SECONDS_WALL" > "$OUT/cyclictest.txt" 2>&1 &
  ct_pid=$!
fi
"$bin/pcc-sim" --lcm-url "$url" --timeout 2 --playout 10 --task "$ROOT/tasks/crank_3r_gamma2.yaml" \
  --start-plan "$plan" --env "$ROOT/sim/env/crank_free.yaml" > "$OUT/sim.txt" 2>&1 &
sim_pid=$!
# shellcheck disable=SC2086
"$bin/pcc-rt" --lcm-url "$url" --plan "$plan" --arm "$ROOT/arms/anthropomorphic_3r_horizontal.yaml" \
  --turns forever $rtprio > "$OUT/rt.txt" 2> "$OUT/rt.err" &
rt_pid=$!
echo "second,vm_rss_kib,vm_lck_kib" > "$OUT/memory.csv"
i=0
while [ "$i" -lt "$SECONDS_WALL" ]; do
  sleep 1
  i=$((i + 1))
  [ -r "/proc/$rt_pid/status" ] || { echo "soak: pcc-rt ended early: $(cat "$OUT/rt.txt" "$OUT/rt.err")" >&2; exit 1; }
  awk -v s="$i" '/^VmRSS:/ {r = $2} /^VmLck:/ {l = $2} END {print s "," r "," l}' "/proc/$rt_pid/status" \
    >> "$OUT/memory.csv"
  [ $((i % 60)) -ne 0 ] || echo "soak: $i of $SECONDS_WALL s" >&2
done
kill -INT "$rt_pid"
status=0
wait "$rt_pid" || status=$?
rt_pid=
wait "$sim_pid" || true
sim_pid=
[ -z "$ct_pid" ] || wait "$ct_pid" || true
ct_pid=
[ "$status" -eq 0 ] || { echo "soak: pcc-rt exited $status: $(cat "$OUT/rt.txt" "$OUT/rt.err")" >&2; exit 1; }
python3 - "$OUT" "$SECONDS_WALL" <<'EOF'
import json, re, sys
out, seconds = sys.argv[1], int(sys.argv[2])
line = open(f"{out}/rt.txt").read().strip().splitlines()[-1]
def num(key):
    m = re.search(rf"\b{key} (-?[0-9.e+-]+)", line)
    return float(m.group(1)) if m else None
stop = re.search(r"at rest in ([0-9.]+) s, after ([0-9]+) passes", open(f"{out}/rt.err").read())
rows = [r.split(",") for r in open(f"{out}/memory.csv").read().split()[1:]]
rss = [(int(s), int(v)) for s, v, _ in rows]
at10 = next((v for s, v in rss if s >= 10), rss[-1][1])
later = [v for s, v in rss if s >= 10]
report = {
    "seconds": seconds,
    "ticks": int(num("ticks")),
    "state": re.search(r"state (\w+)", line).group(1),
    "passes": int(stop.group(2)) if stop else None,
    "plan_s": num("plan_s"),
    "task_error_max": num("task_error_max"),
    "clamped_ticks": int(num("clamped_ticks")),
    "deadline_misses": int(num("deadline_misses")),
    "late_wakeups": int(num("late_wakeups")),
    "late_us_max": int(re.search(r"late_us max (\d+)", line).group(1)),
    "compute_us_p99": int(re.search(r"p99 (\d+)", line).group(1)),
    "compute_us_max": int(re.search(r"compute_us mean [0-9.]+ p99 \d+ max (\d+)", line).group(1)),
    "page_faults_minor": int(re.search(r"page_faults minor (\d+)", line).group(1)),
    "page_faults_major": int(re.search(r"major (\d+)", line).group(1)),
    "bad_frames": int(num("bad_frames")),
    "vm_rss_kib_at_10s": at10,
    "vm_rss_kib_max_after_10s": max(later) if later else None,
    "vm_lck_kib": int(rows[-1][2]) if rows and rows[-1][2] else 0,
    "rt_line": line,
}
# cyclictest's own line: "T: 0 (pid) P:20 I:1000 C: n Min: a Act: b Avg: c Max: d" (microseconds)
try:
    ct = re.search(r"C:\s*(\d+) Min:\s*(\d+) Act:\s*\d+ Avg:\s*(\d+) Max:\s*(\d+)", open(f"{out}/cyclictest.txt").read())
except OSError:
    ct = None
report["cyclictest"] = ({"loops": int(ct.group(1)), "min_us": int(ct.group(2)), "avg_us": int(ct.group(3)),
                         "max_us": int(ct.group(4))} if ct else None)
checks = {
    "memory_flat": bool(later) and max(later) <= at10,
    "ended_at_rest_on_a_pass": report["state"] == "RUN" and stop is not None and report["plan_s"] == report["passes"],
    "task_error": report["task_error_max"] is not None and report["task_error_max"] <= 1e-9,
    "commands_within_limits": report["clamped_ticks"] == 0,
}
report["checks"] = checks
with open(f"{out}/report.json", "w") as f:
    json.dump(report, f, indent=1)
print(json.dumps({k: report[k] for k in report if k != "rt_line"}, indent=1))
sys.exit(0 if all(checks.values()) else 1)
EOF
