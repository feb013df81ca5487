#!/bin/sh
# The runtime's per-tick compute broken down by part (docs/runtime.md): callgrind counts the
# instructions of pcc_runtime_process while rt_noheap_test plays PLAN for ARM over the loopback
# transport (the tick with its feedforward, the supervisor and the message encoding; no sockets),
# and the inclusive count of each part is divided by the ticks.
#   tools/tick_profile.sh BUILD ARM.yaml PLAN.lcm
set -eu
BUILD=$1
ARM=$2
PLAN=$3
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$OUT/cg" --toggle-collect=pcc_runtime_process \
  "$BUILD/bin/rt_noheap_test" "$ARM" "$PLAN" > "$OUT/stdout" 2> "$OUT/stderr" || { cat "$OUT/stderr" >&2; exit 1; }
ticks=$(awk '{print $1; exit}' "$OUT/stdout")
callgrind_annotate --inclusive=yes "$OUT/cg" 2>/dev/null | python3 -c "
import re, sys
ticks = int(sys.argv[1])
parts = [('pcc_runtime_process', 'whole tick (runtime step: poll, supervisor, tick, send)'),
         ('pcc_tick_process', '  tick (model core, steps 2-3)'),
         ('pcc_forward', '    forward map f(q_cmd)'),
         ('pcc_total_jacobian', '    total Jacobian J(q_cmd)'),
         ('pcc_actuator_weight', '    actuator weight W = J_phi^T J_phi'),
         ('pcc_sns_solve', '    SNS'),
         ('actuator_target', '    actuator target h(q) and dynamic feedforward'),
         ('pcc_actuator_cmd_t_encode', '  command message encoding')]
counts = {}
for line in sys.stdin:
    m = re.match(r'\s*([0-9,]+) \([ 0-9.]+%\)\s+\S*?:([A-Za-z_0-9.]+)', line)
    if m:
        name = m.group(2).split('.')[0]
        counts[name] = max(counts.get(name, 0), int(m.group(1).replace(',', '')))
print('instructions per tick (callgrind, %d ticks):' % ticks)
for key, label in parts:
    if key in counts:
        print('  %-62s %8.0f' % (label, counts[key] / ticks))
" "$ticks"
