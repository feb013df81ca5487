#!/bin/sh
# pcc-rt --plan-stream: the plan log played live by lcm-logplayer on LCM multicast inside a
# private network namespace, the plant in memory (--loopback). The runtime plays while the plan
# arrives, through a ring: a whole stream, paced or unpaced, and one through a ring smaller than
# the plan, play exactly like the plan file (the same command at every tick); a stream that
# pauses holds the arm (HOLD, plan dry) and goes on where it stopped. A damaged, missing or
# twice-headed knot ends the run with one line and exit 2 before the player reaches it; a
# stream that stops is given up after --plan-timeout; a headerless stream, a publisher faster
# than the ring and a stream that loses messages in a too small socket buffer are refused, and
# never played past the last knot taken.
# usage: plan_stream_netns_test.sh BIN_DIR PLAN.lcm ARM.yaml WORK_DIR SOURCE_DIR
set -eu
. "$5/tests/netns.sh"
pcc_netns "$0" "$@"
bin=$1 plan=$2 arm=$3 work=$4 src=$5
rm -rf "$work"
mkdir -p "$work"

# the static feedforward: the dynamic one warns on stderr about the plan's moving start, and the
# tests below count the lines there
rt_opts="--arm $arm --loopback --feedforward static"

# stream NAME LOG SPEED [pcc-rt options]: pcc-rt waits for the stream, lcm-logplayer plays LOG;
# pcc-rt's exit status in $rt_status, its stdout, stderr and commands in WORK/NAME.out, .err, .cmd
stream() {
  name=$1 log=$2 speed=$3
  shift 3
  # shellcheck disable=SC2086
  pcc_bg "$bin/pcc-rt" --plan-stream $rt_opts --lcm-url "$PCC_URL" --commands "$work/$name.cmd" "$@" \
    > "$work/$name.out" 2> "$work/$name.err"
  rt=$pcc_pid
  pcc_wait_subscribed "$rt"
  t0=$(date +%s%N)
  pcc_bg lcm-logplayer -s "$speed" -l "$PCC_URL" "$log" > /dev/null
  player=$pcc_pid
  pcc_wait "$rt"
  rt_status=$pcc_status
  elapsed_ms=$((($(date +%s%N) - t0) / 1000000))
  kill -INT "$player" 2>/dev/null || true # INT: the shell reports no signal for it
  pcc_wait "$player"
}

# played NAME: exit 0 and, tick by tick, the plan file's commands (HOLD ticks, which repeat the
# last command, left out); the end line in $line
played() {
  line=$(cat "$work/$1.out")
  echo "$1: exit $rt_status after $elapsed_ms ms: $line"
  [ "$rt_status" = 0 ] || fail "$1: exit $rt_status: $(cat "$work/$1.err")"
  [ "$(field "$line" state)" = RUN ] && [ "$(field "$line" plan_index)" = "$(field "$file_line" plan_index)" ] ||
    fail "$1: not the whole plan played"
  awk '$2 != 2 { $1 = ""; print }' "$work/$1.cmd" | cmp -s - "$work/file.run" ||
    fail "$1: the commands differ from the plan file's"
}

# knot_s K: s of knot K of the plan (passes; the end line's plan_s)
knot_s() {
  python3 -c 'import sys; sys.path[:0] = [sys.argv[1]]; import lcmlog
print(repr(lcmlog.read_plan(sys.argv[2])[1][int(sys.argv[3])].s))' "$src/tools" "$plan" "$1"
}

# refused NAME LINE [LAST]: exit 2 and one line on stderr that starts with "pcc-rt: LINE". Without
# LAST nothing on stdout: no tick ran. With LAST the ticks may have started, but played no
# further than knot LAST, the last one taken
refused() {
  err=$(cat "$work/$1.err")
  echo "$1: exit $rt_status after $elapsed_ms ms: $err"
  [ "$rt_status" = 2 ] || fail "$1: exit $rt_status, expected 2"
  [ "$(wc -l < "$work/$1.err")" = 1 ] || fail "$1: not one line on stderr"
  case $err in "pcc-rt: $2"*) ;; *) fail "$1: expected 'pcc-rt: $2'" ;; esac
  out=$(cat "$work/$1.out")
  if [ $# -lt 3 ]; then
    [ -z "$out" ] || fail "$1: ticked: $out"
  elif [ -n "$out" ]; then
    s=$(field "$out" plan_s)
    echo "$1: ticked to plan_s $s"
    python3 -c 'import sys; sys.exit(not float(sys.argv[1]) <= float(sys.argv[2]) + 5e-7)' "$s" "$(knot_s "$3")" ||
      fail "$1: played to plan_s $s, past knot $3"
  fi
}

# shellcheck disable=SC2086
file_line=$("$bin/pcc-rt" --plan "$plan" $rt_opts --commands "$work/file.cmd") || fail "plan file: $file_line"
echo "plan file:   $file_line"
awk '{ $1 = ""; print }' "$work/file.cmd" > "$work/file.run"
n=$(python3 -c 'import sys; sys.path[:0] = [sys.argv[1]]; import lcmlog; print(len(lcmlog.read_log(sys.argv[2])) - 1)' \
  "$src/tools" "$plan")

# the whole stream at its pace (each knot published when the plan reaches the one before it)
stream whole "$plan" 1 --plan-timeout 5
played whole
[ "$(field "$line" dry_ticks)" = 0 ] || fail "whole: the ring ran dry"

# unpaced (as fast as lcm-logplayer sends): the default ring of 64 KiB holds the whole plan
stream fast "$plan" 1000 --plan-timeout 5
played fast

# a ring of 8 KiB holds 30 knots of 34 doubles (3R-VSA), fewer than the plan's: the player
# releases what it passed; a lead of 0.25 s keeps the stream within the ring
[ "$n" -gt 30 ] || fail "the plan has $n knots, too few for the ring test"
stream ring "$plan" 1 --plan-timeout 5 --ring-kib 8 --stream-lead 0.25
played ring

# pl OP IN OUT [K]: the plan log IN changed: truncate K (the header and the first K knots, the
# header still announcing all), drop K (without knot K: a gap), flip K (one bit of knot K's
# v[0]: its own CRC fails), reseal K (the same, with knot K's own CRC made to match: only the
# header's CRC over all knots fails), noheader, twoheaders K (the header again after knot K),
# pause K (the knots from K on published 1.5 s later)
pl() {
  python3 - "$src/tools" "$@" <<'PY'
import sys
import zlib
sys.path[:0] = [sys.argv[1]]
import lcm
import lcmlog
op, src, dst = sys.argv[2:5]
k = int(sys.argv[5]) if len(sys.argv) > 5 else 0
events = lcmlog.read_log(src)
header, knots = events[0], events[1:]
V0 = 26  # an encoded knot: fingerprint, index, s (8 bytes each), n_v (2), v, crc32 (4)
if op == "truncate":
    events = [header] + knots[:k]
elif op == "drop":
    events = [header] + knots[:k] + knots[k + 1:]
elif op in ("flip", "reseal"):
    data = bytearray(knots[k].data)
    data[V0 + 7] ^= 0x01  # least significant bit of v[0] (big-endian double)
    if op == "reseal":
        data[-4:] = zlib.crc32(bytes(data[:-4])).to_bytes(4, "big")
    knots[k].data = bytes(data)
elif op == "noheader":
    events = knots
elif op == "twoheaders":
    again = lcm.Event(0, knots[k].timestamp, header.channel, header.data)
    events = [header] + knots[:k + 1] + [again] + knots[k + 1:]
elif op == "pause":
    for e in knots[k:]:
        e.timestamp += 1500000
else:
    sys.exit(f"pl: unknown operation {op}")
lcmlog.write_log(dst, events)  # numbered again; timestamps kept, so lcm-logplayer paces them
PY
}

# a pause of 1.5 s before knot 60, longer than the lead: HOLD while dry, then the rest of the
# plan as the file plays it; every HOLD tick repeats the command before it
pl pause "$plan" "$work/pause.lcm" 60
stream pause "$work/pause.lcm" 1 --plan-timeout 5
played pause
[ "$(field "$line" dry_ticks)" -gt 0 ] || fail "pause: never ran dry"
awk '{ s = $2; $1 = ""; $2 = ""; if (s == 2 && $0 != prev) exit 1; prev = $0 }' "$work/pause.cmd" ||
  fail "pause: a HOLD tick changed the command"

pl truncate "$plan" "$work/truncated.lcm" 80
# 2 s: a player descheduled on a loaded machine must not look like the end of the stream
stream truncated "$work/truncated.lcm" 1 --plan-timeout 2
refused truncated "plan stream: stopped at knot 80 of $n (nothing for 2 s)" 79
[ "$(field "$(cat "$work/truncated.out")" dry_ticks)" -gt 0 ] || fail "truncated: never ran dry"
# cut within the lead: the wait for the start gives up, nothing played
pl truncate "$plan" "$work/short.lcm" 10
stream short "$work/short.lcm" 1 --plan-timeout 1
refused short "plan stream: stopped at knot 10 of $n (nothing for 1 s)"

pl drop "$plan" "$work/gap.lcm" 80
stream gap "$work/gap.lcm" 1 --plan-timeout 1
refused gap "plan stream: gap: knot 81 where 80 was due" 79

pl flip "$plan" "$work/crc.lcm" 70
stream crc "$work/crc.lcm" 1 --plan-timeout 1
refused crc "plan stream: knot 70: its CRC does not match (damaged)" 69

# each knot checks out alone: the header's CRC over all knots fails once the last one came
pl reseal "$plan" "$work/reseal.lcm" 40
stream reseal "$work/reseal.lcm" 1 --plan-timeout 1
refused reseal "plan stream: CRC of the knots is " $((n - 1))

pl noheader "$plan" "$work/noheader.lcm"
stream noheader "$work/noheader.lcm" 1 --plan-timeout 1
refused noheader "plan stream: no plan header within 1 s ("
case $(cat "$work/noheader.err") in *"(0 knots"*) fail "noheader: no knot counted" ;; esac

pl twoheaders "$plan" "$work/twoheaders.lcm" 60
stream twoheaders "$work/twoheaders.lcm" 1 --plan-timeout 1
refused twoheaders "plan stream: a second header after 61 of $n knots" 60

# unpaced into a ring of 4 KiB (15 knots, less than the lead of 1 s needs): refused while it
# waits for the start
stream overrun "$plan" 1000 --plan-timeout 1 --ring-kib 4
refused overrun "plan stream: knot 15: the ring of 15 knots is full (the stream is too far ahead)"

# a socket buffer of 4 KiB drops most of an unpaced stream: the loss must be refused as a gap
# (or, when the stream's tail was what got lost, as a stream that stopped), never played past
# the last knot taken; if by chance nothing was lost, the plan must be the whole one
stream lossy "$plan" 1000 --plan-timeout 1 --lcm-url "$PCC_URL&recv_buf_size=4096"
if [ "$rt_status" = 0 ]; then
  played lossy
elif grep -q "stopped at knot" "$work/lossy.err"; then
  k=$(sed -n 's/.*stopped at knot \([0-9]*\) of.*/\1/p' "$work/lossy.err")
  refused lossy "plan stream: stopped at knot " $((k - 1))
else
  k=$(sed -n 's/.*where \([0-9]*\) was due.*/\1/p' "$work/lossy.err")
  if [ "$k" -gt 0 ]; then
    refused lossy "plan stream: gap: knot " $((k - 1))
  else
    refused lossy "plan stream: gap: knot "
  fi
fi
echo PASS
