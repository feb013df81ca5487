#!/bin/sh
# The runtime on an emulated Cortex-M7 (docs/runtime.md, firmware/qemu/): builds the image for
# QEMU's mps2-an500 board with ARM's configuration (pcc-rt-config-c) and PLAN linked in, plays
# TICKS ticks over the loopback plant in qemu-system-arm (semihosting, -icount shift=0), plays the
# same plan with pcc-rt --loopback --commands on the host, and compares every tick's state and
# actuator command (largest difference <= 1e-12). The plan store's pool is sized for the plan:
# its knots times 1 + 3 (n_q + m_x) doubles (pcc_plan_store.h). Writes OUT/report.json: the
# difference, the instructions per tick (SysTick counts at 25 MHz of a 1 GHz instruction clock:
# 40 instructions a count), flash (text + data) and RAM (data + bss) of the image.
#   tools/firmware_qemu.sh BUILD OUT ARM.yaml PLAN.lcm TICKS
#   tools/firmware_qemu.sh BUILD      (make firmware-qemu: one periodic turn of the crank, sec.
#                                      4.6, on the 3R-VSA arm and 2 s of the 5R-VSA general task,
#                                      sec. 2.6; in QEMU_DIR, by default BUILD/qemu)
# Exits 77 (ctest SKIP_RETURN_CODE) when arm-none-eabi-gcc or qemu-system-arm is missing.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
for tool in arm-none-eabi-gcc arm-none-eabi-size qemu-system-arm; do
  command -v "$tool" >/dev/null 2>&1 || { echo "skipped: $tool not installed"; exit 77; }
done
if [ $# -eq 1 ]; then
  BUILD=$1
  DIR=${QEMU_DIR:-$BUILD/qemu}
  mkdir -p "$DIR"
  "$BUILD/bin/pcc-plan" global "$ROOT/tasks/crank_3r_gamma2.yaml" --out "$DIR/crank_turn.lcm" 2>"$DIR/plan.log" ||
    { cat "$DIR/plan.log" >&2; exit 1; }
  sed 's/execution: {duration_s: 10,/execution: {duration_s: 2,/' "$ROOT/tasks/planar_5r_general.yaml" \
    >"$DIR/planar_5r_general_2s.yaml"
  "$BUILD/bin/pcc-plan" instantaneous "$DIR/planar_5r_general_2s.yaml" --out "$DIR/planar_5r_2s.lcm" \
    2>"$DIR/plan.log" || { cat "$DIR/plan.log" >&2; exit 1; }
  sh "$0" "$BUILD" "$DIR/crank_3r" "$ROOT/arms/anthropomorphic_3r_horizontal.yaml" "$DIR/crank_turn.lcm" 4000
  sh "$0" "$BUILD" "$DIR/planar_5r" "$ROOT/arms/planar_5r.yaml" "$DIR/planar_5r_2s.lcm" 2000
  exit 0
fi
BUILD=$1
OUT=$2
ARM=$3
PLAN=$4
TICKS=$5
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
"$BUILD/bin/pcc-rt-config-c" "$ARM" "$OUT/config.c"
cp "$PLAN" "$OUT/plan.lcm"
# the plan store's pool: the knots pcc-rt --check counts, 1 + 3 (n_q + m_x) doubles each (n_q and
# m_x from the header, the first event of the log; at most 1 + 3 (16 + 9) = 76)
knots=$("$BUILD/bin/pcc-rt" --check --plan "$PLAN" --arm "$ARM" 2>"$OUT/check.log" |
  sed -n 's/.* ok: \([0-9]*\) knots.*/\1/p')
[ -n "$knots" ] || { cat "$OUT/check.log" >&2; echo "firmware-qemu: pcc-rt --check refused $PLAN" >&2; exit 1; }
stride=$(python3 - "$PLAN" <<'PY'
import struct, sys
log = open(sys.argv[1], "rb").read(28 + 255 + 72)
ch_len = struct.unpack(">i", log[20:24])[0]
# pcc.plan_header_t: fingerprint, utime, format_version, arm_name, arm_crc32, n_joints, m_p, n_q, m_x
n_q, m_x = struct.unpack(">ii", log[28 + ch_len + 64:28 + ch_len + 72])
print(1 + 3 * (n_q + m_x))
PY
)
pool=$((knots * stride))
cmake -S "$ROOT/firmware/qemu" -B "$OUT/build" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$ROOT/cmake/arm-none-eabi-m7.cmake" \
  -DPCC_QEMU_CONFIG_C="$OUT/config.c" -DPCC_QEMU_PLAN="$OUT/plan.lcm" -DPCC_QEMU_TICKS="$TICKS" \
  -DPCC_QEMU_POOL_DOUBLES="$pool" >"$OUT/configure.log" 2>&1 ||
  { cat "$OUT/configure.log" >&2; echo "firmware-qemu: configure failed" >&2; exit 1; }
# ctest runs two tests at once: one job here keeps the machine at two.
cmake --build "$OUT/build" -j 1 >"$OUT/build.log" 2>&1 ||
  { tail -n 40 "$OUT/build.log" >&2; echo "firmware-qemu: build failed" >&2; exit 1; }
elf=$OUT/build/pcc_qemu.elf
status=0
timeout 600 qemu-system-arm -M mps2-an500 -nographic -semihosting -icount shift=0 -kernel "$elf" \
  >"$OUT/target.txt" 2>"$OUT/qemu.err" || status=$?
[ "$status" -eq 0 ] || { cat "$OUT/qemu.err" >&2; tail -n 3 "$OUT/target.txt" >&2;
  echo "firmware-qemu: the image ended with status $status" >&2; exit 1; }
"$BUILD/bin/pcc-rt" --plan "$PLAN" --arm "$ARM" --loopback --ticks "$TICKS" --commands "$OUT/host.txt" \
  >"$OUT/host.log" 2>&1 || { cat "$OUT/host.log" >&2; exit 1; }
set -- $(arm-none-eabi-size "$elf" | awk 'NR == 2 {print $1, $2, $3}')
plan_bytes=$(wc -c < "$PLAN")
python3 - "$OUT" "$TICKS" "$1" "$2" "$3" "$plan_bytes" "$pool" "$knots" <<'PY'
import json, struct, sys
out, ticks, text, data, bss, plan_bytes, pool, knots = sys.argv[1], int(sys.argv[2]), *map(int, sys.argv[3:])
host = [l.split() for l in open(f"{out}/host.txt")]
target, counts = [], None
for line in open(f"{out}/target.txt"):
    f = line.split()
    if f and f[0] == "systick_counts_per_tick":
        counts = dict(min=int(f[2]), mean=int(f[4]), max=int(f[6]))
    elif f:
        target.append(f)
if len(host) != ticks or len(target) != ticks or counts is None:
    sys.exit(f"firmware-qemu: {len(host)} host and {len(target)} target ticks of {ticks}")
worst, states = 0.0, 0
for h, t in zip(host, target):
    if h[0] != t[0]:
        sys.exit(f"firmware-qemu: tick {h[0]} on the host, {t[0]} on the target")
    states += h[1] != t[1]
    for a, b in zip(h[2:], t[2:]):
        worst = max(worst, abs(float.fromhex(a) - struct.unpack(">d", bytes.fromhex(b))[0]))
report = {"ticks": ticks, "command_max_abs_diff": worst, "state_mismatches": states,
          "instructions_per_tick": {k: 40 * v for k, v in counts.items()},
          "flash_bytes": text + data, "ram_bytes": data + bss,
          "plan_bytes": plan_bytes, "plan_knots": knots, "plan_pool_bytes": 8 * pool}
json.dump(report, open(f"{out}/report.json", "w"), indent=2)
print(f"firmware-qemu: {ticks} ticks, commands within {worst:.3g} of the host's, {states} state mismatches; "
      f"instructions per tick {40 * counts['mean']} (min {40 * counts['min']}, max {40 * counts['max']}); "
      f"flash {text + data} bytes (plan {plan_bytes}), RAM {data + bss} bytes (plan pool {8 * pool}, {knots} knots)")
sys.exit(0 if worst <= 1e-12 and states == 0 else 1)
PY
