#!/bin/sh
# The LCM runs of `make demo`, inside a private network namespace (docs/architecture.md: multicast on its own
# loopback only). Each run starts pcc-sim, optionally lcm-logger, then pcc-rt, waits for both and
# stops the logger; every process is cleaned up by PID. Outputs go to OUT/<run>.{lcm,csv,rt,sim}.
# usage: demo_netns.sh BIN ROOT OUT   (re-executes itself in a namespace, tools/netns_run.sh)
set -eu
[ "${PCC_IN_NETNS:-}" = 1 ] || exec sh "$(dirname "$0")/netns_run.sh" sh "$0" "$@"
bin=$1 root=$2 out=$3
url='udpm://239.255.76.67:7667?ttl=0'
# real-time priority for the runtime and the plant where allowed: the shared machine's other load
# then delays their ticks less (the runs work without it, with more late wake-ups)
rtprio=
if chrt -f 20 true 2>/dev/null; then rtprio="chrt -f 20"; else echo "demo: no SCHED_FIFO here; running at normal priority" >&2; fi
sim_pid= rt_pid= log_pid=
cleanup() {
  for p in $rt_pid $sim_pid $log_pid; do kill "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

# run NAME LOG(0|1) RT_TICKS "SIM ARGS" "RT ARGS"
run() {
  name=$1 logging=$2 ticks=$3 sim_args=$4 rt_args=$5
  echo "demo: run $name" >&2
  rm -f "$out/$name.lcm"
  if [ "$logging" = 1 ]; then
    lcm-logger -q -f --lcm-url="$url" "$out/$name.lcm" &
    log_pid=$!
    sleep 0.3
  fi
  # shellcheck disable=SC2086
  $rtprio "$bin/pcc-sim" --lcm-url "$url" --timeout 0.5 --playout 10 --log-state "$out/$name.csv" $sim_args > "$out/$name.sim" &
  sim_pid=$!
  # shellcheck disable=SC2086
  $rtprio "$bin/pcc-rt" --lcm-url "$url" --ticks "$ticks" $rt_args > "$out/$name.rt" || {
    echo "demo: pcc-rt failed in run $name: $(cat "$out/$name.rt")" >&2; exit 1; }
  rt_pid=
  wait "$sim_pid" || { echo "demo: pcc-sim failed in run $name: $(cat "$out/$name.sim")" >&2; exit 1; }
  sim_pid=
  if [ -n "$log_pid" ]; then
    sleep 0.3
    kill -INT "$log_pid" 2>/dev/null || true
    wait "$log_pid" || true
    log_pid=
  fi
  cat "$out/$name.rt" "$out/$name.sim" >&2
}

# the plans' ticks, from pcc-rt --check
crank_samples=$(sed -n 's/.* \([0-9]*\) ticks at .*/\1/p' "$out/crank_plan.check")
block_samples=$(sed -n 's/.* \([0-9]*\) ticks at .*/\1/p' "$out/block_plan.check")
crank_task=$root/tasks/crank_3r_gamma2.yaml
block_task=$root/tasks/block_3r.yaml
horizontal=$root/arms/anthropomorphic_3r_horizontal.yaml
vertical=$root/arms/anthropomorphic_3r.yaml
probes=$(python3 -c "import sys; n=int(sys.argv[1]); print(','.join('%.3f' % (1.0 + i * (n / 1000.0 - 2.0) / 9) for i in range(10)))" "$crank_samples")

# three crank turns without load, probed at 10 times
run crank 1 $((crank_samples + 500)) \
  "--task $crank_task --start-plan $out/crank_plan.lcm --env $root/sim/env/crank_free.yaml --probe-times $probes" \
  "--plan $out/crank_plan.lcm --arm $horizontal"
# the link lost at 3 s: the runtime must hold within its stale limit (and stop before FAULT, 1 s later)
run link_loss 1 3400 \
  "--task $crank_task --start-plan $out/crank_plan.lcm --env $root/sim/env/crank_free.yaml --link-loss-at 3 --duration 4.5" \
  "--plan $out/crank_plan.lcm --arm $horizontal"
# the crank centre 5 mm off, the runtime told so
run crank_offset 1 $((crank_samples + 500)) \
  "--task $crank_task --start-plan $out/crank_plan.lcm --env $root/sim/env/crank_offset.yaml" \
  "--plan $out/crank_plan.lcm --arm $horizontal --task-offset 0.005,0"
# the block task in the vertical plane, with and without gravity compensation, then held 3 s
for ff in dynamic none; do
  run block_gravity_$ff 0 $((block_samples + 3000)) "--task $block_task" \
    "--plan $out/block_plan.lcm --arm $vertical --feedforward $ff"
done
# the block task pushed 5 mm into a wall at its end: planned compliance, then every VSA stiff
run wall_planned 0 $((block_samples + 2000)) "--task $block_task --env $root/sim/env/block_end_wall.yaml" \
  "--plan $out/block_plan.lcm --arm $vertical --task-offset 0.005,0"
run wall_min_compliance 0 $((block_samples + 2000)) "--task $block_task --env $root/sim/env/block_end_wall.yaml" \
  "--plan $out/block_plan.lcm --arm $vertical --task-offset 0.005,0 --min-compliance"
# the recorded crank run played back: its commands into a fresh pcc-sim
echo "demo: replaying $out/crank.lcm into pcc-sim" >&2
$rtprio "$bin/pcc-sim" --lcm-url "$url" --timeout 0.5 --playout 10 --log-state "$out/crank_replay.csv" \
  --task "$crank_task" --start-plan "$out/crank_plan.lcm" --env "$root/sim/env/crank_free.yaml" > "$out/crank_replay.sim" &
sim_pid=$!
sleep 0.3
lcm-logplayer -e '^PCC_ACTUATOR_CMD$' -l "$url" "$out/crank.lcm"
wait "$sim_pid" || { echo "demo: pcc-sim failed in the replay: $(cat "$out/crank_replay.sim")" >&2; exit 1; }
sim_pid=
cat "$out/crank_replay.sim" >&2
