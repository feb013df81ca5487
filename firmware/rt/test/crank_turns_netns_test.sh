#!/bin/sh
# Thirty turns of the crank (sec. 4.6) with 2 s ramps, 122 s of plan, 122,001 ticks: played from
# the periodic plan file (one pass of knots) and streamed by lcm-logplayer as the unrolled plan
# (every pass, 30 times the knots) into pcc-rt --plan-stream through its 64 KiB ring, both
# against the in-memory plant and 10 times faster than real time (--time-scale 0.1,
# lcm-logplayer -s 10), inside a private network namespace. Both must play every tick and end in
# RUN at the plan's last tick, the stream without running dry; their end states agree.
# usage: crank_turns_netns_test.sh BIN_DIR TASK.yaml ARM.yaml WORK_DIR SOURCE_DIR
set -eu
. "$5/tests/netns.sh"
pcc_netns "$0" "$@"
bin=$1 task=$2 arm=$3 work=$4
rm -rf "$work"
mkdir -p "$work"

"$bin/pcc-plan" global "$task" --turns 30 --ramp 2 --summary "$work/periodic.json" --out "$work/periodic.lcm" \
  2> "$work/plan.log" || fail "pcc-plan: $(tail -n 1 "$work/plan.log")"
"$bin/pcc-plan" global "$task" --turns 30 --ramp 2 --unroll --out "$work/unrolled.lcm" \
  2> "$work/plan.log" || fail "pcc-plan --unroll: $(tail -n 1 "$work/plan.log")"
echo "plans: periodic $(wc -c < "$work/periodic.lcm") bytes, unrolled $(wc -c < "$work/unrolled.lcm") bytes"

file_line=$("$bin/pcc-rt" --plan "$work/periodic.lcm" --arm "$arm" --loopback --time-scale 0.1) ||
  fail "plan file: $file_line"
echo "file:     $file_line"
[ "$(field "$file_line" state)" = RUN ] && [ "$(field "$file_line" plan_index)" = 122000 ] &&
  [ "$(field "$file_line" plan_s)" = 30.000000 ] || fail "the file did not play to its end"

pcc_bg "$bin/pcc-rt" --plan-stream --arm "$arm" --lcm-url "$PCC_URL" --loopback --time-scale 0.1 \
  --stream-lead 1 --plan-timeout 5 > "$work/stream.out" 2> "$work/stream.err"
rt=$pcc_pid
pcc_wait_subscribed "$rt"
pcc_bg lcm-logplayer -s 10 -l "$PCC_URL" "$work/unrolled.lcm"
player=$pcc_pid
pcc_wait "$rt"
rt_status=$pcc_status
kill -INT "$player" 2>/dev/null || true
pcc_wait "$player"
stream_line=$(cat "$work/stream.out")
echo "streamed: $stream_line"
[ "$rt_status" = 0 ] || fail "stream: exit $rt_status: $(cat "$work/stream.err")"
[ "$(field "$stream_line" state)" = RUN ] && [ "$(field "$stream_line" plan_index)" = 122000 ] ||
  fail "the stream did not play to its end"
[ "$(field "$stream_line" dry_ticks)" = 0 ] || fail "the stream ran dry"
[ "$(field "$stream_line" task_error)" = "$(field "$file_line" task_error)" ] ||
  fail "file and stream end with different task errors"
echo "ok"
