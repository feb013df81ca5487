# Shared part of the tests that run processes on LCM multicast (sourced, POSIX sh). docs/architecture.md:
# such traffic stays inside a private network namespace the test makes; nothing is published on
# the host's interfaces.
#   . tests/netns.sh; pcc_netns "$0" "$@"   the script again inside a namespace (tools/netns_run.sh:
#                                          `unshare -n` or `unshare -rn`), exit 77 when neither works
#   pcc_bg CMD...                           starts CMD in the background; its PID in $pcc_pid
#   pcc_wait PID                            waits for it; its exit status in $pcc_status
#   pcc_wait_subscribed PID [PORT]          until PID has a UDP socket on the LCM port (7667)
#   fail MESSAGE...                         "FAIL: MESSAGE" and exit 1
#   field LINE KEY                          the value after KEY in an end line of "key value" pairs

PCC_URL='udpm://239.255.76.67:7667?ttl=0'
pcc_pids=

pcc_netns() {
  if [ "${PCC_IN_NETNS:-}" != 1 ]; then
    # tools/netns_run.sh makes the namespace and runs the script again inside it
    d=$(cd "$(dirname "$1")" && pwd)
    while [ ! -f "$d/tools/netns_run.sh" ] && [ "$d" != / ]; do d=$(dirname "$d"); done
    exec sh "$d/tools/netns_run.sh" sh "$@"
  fi
  trap pcc_cleanup EXIT
}

# every process this test started and has not waited for, by PID
pcc_cleanup() {
  for p in $pcc_pids; do
    kill "$p" 2>/dev/null || true
  done
}

pcc_bg() {
  "$@" &
  pcc_pid=$!
  pcc_pids="$pcc_pids $pcc_pid"
}

pcc_wait() {
  pcc_status=0
  wait "$1" || pcc_status=$?
  rest=
  for p in $pcc_pids; do
    [ "$p" = "$1" ] || rest="$rest $p"
  done
  pcc_pids=$rest
}

# A subscriber that is not listening yet would miss the first messages (a plan's header): wait
# until the process has bound the LCM port, at most 10 s.
pcc_wait_subscribed() {
  i=0
  while [ $i -lt 200 ]; do
    if ss -Hunap "sport = :${2:-7667}" 2>/dev/null | grep -q "pid=$1,"; then
      sleep 0.1 # LCM joins the multicast group just after binding
      return 0
    fi
    kill -0 "$1" 2>/dev/null || return 1
    sleep 0.05
    i=$((i + 1))
  done
  echo "FAIL: process $1 did not subscribe within 10 s"
  return 1
}

fail() {
  echo "FAIL: $*"
  exit 1
}

field() {
  echo "$1" | awk -v k="$2" '{ for (i = 2; i < NF; i++) if ($i == k) { print $(i + 1); exit } }'
}
