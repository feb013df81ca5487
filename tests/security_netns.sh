#!/bin/sh
# The command path under attack (docs/security.md), inside a private network namespace. An
# attacker on the LCM group without the deployment's key (tests/security/attacker.py) publishes
# forged and unauthenticated offsets, fake joint states, truncated, replayed and stale copies of
# genuine states and replayed commands while pcc-rt (signed plan, --auth-key, --trust-key) and
# pcc-sim (--auth-key) play a 3 s block plan; lcm-logger records it. Checked: every attack
# message is refused and counted by pcc-rt or pcc-sim, by reason, exactly as the attacker sent
# them and as the recorded log, checked with the key, classifies them; pcc-rt never left RUN and
# its commands are those of a run without the attacker, tick for tick. An unsigned plan, one
# signed by another key, and both streamed, are refused with one line and exit 2. Without keys,
# the input limits: 50 mm offsets and jumping states are refused and counted, never applied, and
# hold the arm (reason REFUSED) while they last.
# usage: security_netns.sh ROOT BIN_DIR WORK_DIR
set -eu
. "$1/tests/netns.sh"
pcc_netns "$0" "$@"
root=$1 bin=$2 work=$3
command -v lcm-logger > /dev/null || { echo "SKIP: lcm-logger not installed"; exit 77; }
rm -rf "$work"
mkdir -p "$work"
export PCC_BUILD_DIR="${PCC_BUILD_DIR:-$(dirname "$bin")}"
scale=2
sed 's/execution: {duration_s: 10, rate_hz: 1000}/execution: {duration_s: 3, rate_hz: 1000}/' \
  "$root/tasks/block_3r.yaml" > "$work/task.yaml"
arm=$root/arms/anthropomorphic_3r.yaml
"$bin/pcc-keygen" hmac "$work/lab.key" > /dev/null
"$bin/pcc-keygen" sign "$work/planner.key" > /dev/null
"$bin/pcc-keygen" sign "$work/other.key" > /dev/null
for p in signed:planner unsigned: other:other; do
  name=${p%%:*} key=${p#*:}
  # shellcheck disable=SC2046
  "$bin/pcc-plan" instantaneous "$work/task.yaml" --out "$work/$name.lcm" \
    $( [ -n "$key" ] && echo "--sign $work/$key.key" ) > /dev/null
done

# play NAME ATTACK [auth|plain]: pcc-sim, pcc-rt and lcm-logger; with ATTACK = 2 tools/pcc_offset.py
# with the key from 1 s after pcc-rt subscribed; with ATTACK = 1 the attacker runs
# from 1 s after pcc-rt subscribed, for 3 s (plain: 0.6 s, which holds the arm for about 300
# ticks, short of the supervisor's FAULT after 1000). Outputs WORK/NAME.{lcm,rt,sim,cmd,attack}
play() {
  name=$1 attack=$2 mode=${3:-auth}
  if [ "$mode" = auth ]; then
    sim_auth="--auth-key $work/lab.key"
    rt_auth="--auth-key $work/lab.key --trust-key $work/planner.key.pub"
  else
    sim_auth= rt_auth=
  fi
  pcc_bg lcm-logger -q -f --lcm-url="$PCC_URL" "$work/$name.lcm"
  logger=$pcc_pid
  pcc_wait_subscribed "$logger"
  # shellcheck disable=SC2086
  pcc_bg "$bin/pcc-sim" --task "$work/task.yaml" --lcm-url "$PCC_URL" --time-scale $scale --timeout 2 $sim_auth \
    > "$work/$name.sim"
  sim=$pcc_pid
  # shellcheck disable=SC2086
  pcc_bg "$bin/pcc-rt" --plan "$work/signed.lcm" --arm "$arm" --lcm-url "$PCC_URL" --feedforward static \
    --time-scale $scale --stale-ticks 200 --commands "$work/$name.cmd" $rt_auth > "$work/$name.rt"
  rt=$pcc_pid
  attacker=
  if [ "$attack" = 1 ]; then
    pcc_wait_subscribed "$rt"
    sleep 1
    # shellcheck disable=SC2046
    pcc_bg python3 "$root/tests/security/attacker.py" --url "$PCC_URL" \
      $( [ "$mode" = plain ] && echo --plain --duration 0.6 || echo --duration 3 ) > "$work/$name.attack"
    attacker=$pcc_pid
  elif [ "$attack" = 2 ]; then
    pcc_wait_subscribed "$rt"
    sleep 1
    pcc_bg python3 "$root/tools/pcc_offset.py" --lcm-url "$PCC_URL" --auth-key "$work/lab.key" --dx 0.002,0 \
      --ramp 0.3 --hold 0.3 --rate 100 > "$work/$name.attack"
    attacker=$pcc_pid
  fi
  pcc_wait "$rt"
  rt_status=$pcc_status
  [ -z "$attacker" ] || pcc_wait "$attacker"
  pcc_wait "$sim"
  kill -INT "$logger"
  pcc_wait "$logger"
  echo "$name: pcc-rt exit $rt_status"
  cat "$work/$name.rt" "$work/$name.sim"
  [ -z "$attacker" ] || echo "$name: sent $(cat "$work/$name.attack")"
  [ "$rt_status" = 0 ] || fail "$name: pcc-rt exit $rt_status"
}

play base 0
play attacked 1
# the commands of every RUN tick, without the tick number: the same in both runs
awk '$2 == 1 { $1 = ""; print }' "$work/base.cmd" > "$work/base.run"
awk '$2 == 1 { $1 = ""; print }' "$work/attacked.cmd" > "$work/attacked.run"
[ "$(awk '$2 >= 2' "$work/base.cmd" "$work/attacked.cmd" | wc -l)" = 0 ] || fail "a run left RUN (HOLD or FAULT)"
cmp -s "$work/base.run" "$work/attacked.run" || fail "the attacked run's commands differ from the base run's"
echo "commands: $(wc -l < "$work/attacked.run") RUN ticks, identical with and without the attacker"

python3 - "$root" "$work" <<'PY'
import json, sys
root, work = sys.argv[1:]
sys.path.insert(0, f"{root}/tools")
sys.path.insert(0, f"{root}/tests/security")
import lcmlog, pcc_auth
from end_lines import end

sent = json.load(open(f"{work}/attacked.attack"))
rt, sim = end(f"{work}/attacked.rt", "pcc-rt: auth"), end(f"{work}/attacked.sim", "pcc-sim: auth")
rt_main = end(f"{work}/attacked.rt", "pcc-rt: ticks")
want_rt = {"forged": sent["offset_forged"] + sent["state_forged"],
           "unauthenticated": sent["offset_unauth"] + sent["state_unauth"],
           "truncated": sent["state_cut"], "replayed": sent["state_replay"], "stale": sent["state_stale"]}
got_rt = {k: int(rt[k]) for k in want_rt}
print("pcc-rt refused:", got_rt, "of", {k: v for k, v in sent.items() if k != "cmd_replay"})
print("pcc-sim refused: replayed", sim["replayed"], "of cmd_replay", sent["cmd_replay"])
assert all(v > 0 for v in sent.values()), f"FAIL: an attack kind was not sent: {sent}"
assert got_rt == want_rt, f"FAIL: pcc-rt counted {got_rt}, the attacker sent {want_rt}"
assert int(rt["refused"]) == sum(want_rt.values()) == int(rt_main["auth_refused"])
assert int(sim["replayed"]) == sent["cmd_replay"] and int(sim["refused"]) == sent["cmd_replay"], "FAIL: pcc-sim"
assert rt_main["offsets_refused"] == "0" and rt_main["states_refused"] == "0" and rt_main["bad_frames"] == "0"

# the recorded log, checked with the key as a receiver would
key = pcc_auth.read_key(f"{work}/lab.key")
events = [e for e in lcmlog.read_log(f"{work}/attacked.lcm") if e.channel.startswith("PCC_")]
by = {}
for ev, payload, reason in lcmlog.authenticate(events, key):
    by.setdefault(ev.channel, {}).setdefault(reason, 0)
    by[ev.channel][reason] += 1
print("recorded log:", json.dumps(by, sort_keys=True))
st, off, cmd = by["PCC_JOINT_STATE"], by["PCC_TASK_OFFSET"], by["PCC_ACTUATOR_CMD"]
assert off == {"forged": sent["offset_forged"], "unauthenticated": sent["offset_unauth"]}, off
assert {k: v for k, v in st.items() if k != "taken"} == {
    "forged": sent["state_forged"], "unauthenticated": sent["state_unauth"], "truncated": sent["state_cut"],
    "replayed": sent["state_replay"], "stale": sent["state_stale"]}, st
assert cmd.get("replayed") == sent["cmd_replay"] and set(cmd) == {"taken", "replayed"}, cmd
assert set(by["PCC_RT_STATUS"]) == {"taken"}
status_t = lcmlog.load_types().rt_status_t
statuses = [lcmlog.decode(status_t, p) for ev, p, r in lcmlog.authenticate(events, key)
            if ev.channel == "PCC_RT_STATUS" and r == "taken"]
last = statuses[-1]
assert last.auth_refused == sum(want_rt.values()) and last.offsets_refused == 0, last.auth_refused
assert max(s.task_error for s in statuses) < 1e-6, "an offset was applied"
print(f"status: {len(statuses)} messages, auth_refused {last.auth_refused}, task error max "
      f"{max(s.task_error for s in statuses):.3g}: nothing applied")
PY

# an operator with the key: tools/pcc_offset.py's authenticated offsets (a 2 mm ramp) are taken
play operator 2
python3 - "$root" "$work" <<'PY'
import sys
root, work = sys.argv[1:]
sys.path.insert(0, f"{root}/tests/security")
from end_lines import end
rt, main = end(f"{work}/operator.rt", "pcc-rt: auth"), end(f"{work}/operator.rt", "pcc-rt: ticks")
sent = int(open(f"{work}/operator.attack").read().split()[1])
states = int(end(f"{work}/operator.sim", "pcc-sim: auth")["sealed"])
print(f"operator: {sent} offsets sent, pcc-rt took {rt['taken']} messages, refused {rt['refused']}, "
      f"offsets refused {main['offsets_refused']}")
assert rt["refused"] == "0" and main["offsets_refused"] == "0" and int(rt["taken"]) >= sent
PY
awk '$2 == 1 { $1 = ""; print }' "$work/operator.cmd" | cmp -s - "$work/base.run" &&
  fail "operator: the offsets changed no command"
echo "operator: the commands follow the offset"

# plans: unsigned, signed by another key, and both streamed, refused; the signed one plays
refused_plan() {
  name=$1 want=$2
  shift 2
  status=0
  "$@" > "$work/$name.out" 2> "$work/$name.err" || status=$?
  echo "$name: exit $status: $(cat "$work/$name.err")"
  [ "$status" = 2 ] && [ "$(wc -l < "$work/$name.err")" = 1 ] || fail "$name: expected exit 2 and one line"
  grep -q "$want" "$work/$name.err" || fail "$name: expected '$want'"
  [ ! -s "$work/$name.out" ] || fail "$name: ticked"
}
trust="--trust-key $work/planner.key.pub"
# shellcheck disable=SC2086
refused_plan unsigned_file "not signed" "$bin/pcc-rt" --plan "$work/unsigned.lcm" --arm "$arm" --loopback $trust
# shellcheck disable=SC2086
refused_plan other_file "not trusted" "$bin/pcc-rt" --plan "$work/other.lcm" --arm "$arm" --loopback $trust
for name in unsigned other signed; do
  # shellcheck disable=SC2086
  pcc_bg "$bin/pcc-rt" --plan-stream --arm "$arm" --loopback --lcm-url "$PCC_URL" --check --plan-timeout 5 $trust \
    > "$work/stream_$name.out" 2> "$work/stream_$name.err"
  rt=$pcc_pid
  pcc_wait_subscribed "$rt"
  pcc_bg lcm-logplayer -l "$PCC_URL" "$work/$name.lcm"
  player=$pcc_pid
  pcc_wait "$rt"
  stream_status=$pcc_status
  kill -INT "$player" 2>/dev/null || true
  pcc_wait "$player"
  echo "stream $name: exit $stream_status: $(cat "$work/stream_$name.out" "$work/stream_$name.err")"
  case $name in
    unsigned) [ "$stream_status" = 2 ] && grep -q "^pcc-rt: plan stream: not signed" "$work/stream_$name.err" ||
                fail "stream unsigned: not refused" ;;
    other) [ "$stream_status" = 2 ] && grep -q "^pcc-rt: plan stream: signed by a key that is not trusted" \
             "$work/stream_$name.err" || fail "stream other: not refused" ;;
    signed) [ "$stream_status" = 0 ] && grep -q "ok: .*signed by" "$work/stream_$name.out" ||
              fail "stream signed: not taken" ;;
  esac
done

# no keys: the input limits alone
play plain 1 plain
python3 - "$root" "$work" <<'PY'
import json, sys
root, work = sys.argv[1:]
sys.path.insert(0, f"{root}/tools")
sys.path.insert(0, f"{root}/tests/security")
import lcmlog
from end_lines import end
sent = json.load(open(f"{work}/plain.attack"))
rt = end(f"{work}/plain.rt", "pcc-rt: ticks")
print(f"no keys: offsets refused {rt['offsets_refused']} of {sent['offset_unauth']}, states refused "
      f"{rt['states_refused']} of {sent['state_unauth']}")
assert int(rt["offsets_refused"]) == sent["offset_unauth"] and int(rt["states_refused"]) == sent["state_unauth"]
pcc = lcmlog.load_types()
decoded, _ = lcmlog.decode_events([e for e in lcmlog.read_log(f"{work}/plain.lcm") if e.channel == "PCC_RT_STATUS"],
                                  {"PCC_RT_STATUS": pcc.rt_status_t})
st = [m for _, m in decoded["PCC_RT_STATUS"]]
held = [s for s in st if s.state == 2]
assert held and all(s.reason == 6 for s in held), "FAIL: no HOLD for REFUSED"
assert max(s.task_error for s in st) < 1e-6, "FAIL: an offset was applied"
assert st[-1].state == 1 and st[-1].offsets_refused == sent["offset_unauth"]
print(f"no keys: HOLD (REFUSED) for {len(held)} ticks while the attack lasted, then RUN to the end; task error max "
      f"{max(s.task_error for s in st):.3g}")
PY
echo "PASS"
