#!/bin/sh
# make demo: plans the thesis block task (sec. 2.5) from both starts (psi = 0 and pi, elbow up)
# and writes the summary, CSV, plot and plan of each under BUILD/demo/.
set -eu
BUILD=${1:-build}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=$BUILD/demo
mkdir -p "$OUT"
for start in "psi0:0" "psipi:pi"; do
  name=block_3r_${start%%:*}
  "$BUILD/bin/pcc-plan" instantaneous "$ROOT/tasks/block_3r.yaml" --psi "${start#*:}" --elbow up \
    --summary "$OUT/$name.json" --csv "$OUT/$name.csv" --plot "$OUT/$name.png" --out "$OUT/$name.lcm"
done
python3 - "$OUT" <<'PY'
import json, math, sys
out = sys.argv[1]
for name in ("block_3r_psi0", "block_3r_psipi"):
    s = json.load(open(f"{out}/{name}.json"))
    q0 = s["q0"]
    print(f"{name}: {s['status']}, cost {s['cost']:.4f}, max task error {s['max_task_error']:.1e}, "
          f"events {len(s['events'])}")
    print("  q0 = [" + ", ".join(f"{math.degrees(v):.1f} deg" for v in q0[:3]) + ", "
          + ", ".join(f"{v:.4g}" for v in q0[3:]) + "]")
    print(f"  {out}/{name}.png  {out}/{name}.csv  {out}/{name}.lcm ({s['plan']['samples']} samples)")
PY
