#!/usr/bin/env python3
"""An attacker on the LCM group of a pcc deployment (docs/security.md, threat model): it can
send and receive any message on the group but holds no key of the deployment (it has its own).
For --duration seconds it publishes, at --rate messages per second per kind:

  offset_unauth   pcc.task_offset_t of 50 mm, no trailer              -> refused: unauthenticated
  offset_forged   the same, sealed with the attacker's own key        -> forged
  state_unauth    a pcc.joint_state_t far from the arm, no trailer    -> unauthenticated
  state_forged    the same, sealed with the attacker's key            -> forged
  state_cut       a genuine state received, 20 bytes cut off          -> truncated
  state_replay    a genuine state received, sent again at once        -> replayed
  cmd_replay      a genuine pcc.actuator_cmd_t, sent again at once    -> replayed (by the plant)
  state_stale     a genuine state received 2.5 s before, sent again   -> stale

With --plain (a deployment without keys) only offset_unauth and state_unauth, sent as they
are. Prints {kind: count} as JSON at the end."""
import argparse
import collections
import json
import os
import secrets
import sys
import time

import lcm

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import lcmlog  # noqa: E402
import pcc_auth  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", required=True)
    ap.add_argument("--duration", type=float, default=4.0)
    ap.add_argument("--rate", type=float, default=50.0)
    ap.add_argument("--m-x", type=int, default=5)
    ap.add_argument("--n-q", type=int, default=6)
    ap.add_argument("--plain", action="store_true")
    ap.add_argument("--offset", type=float, default=0.05, help="offset to send, L (default 50 mm)")
    a = ap.parse_args()
    pcc = lcmlog.load_types()
    lc = lcm.LCM(a.url)
    own = pcc_auth.Sealer(secrets.token_bytes(32))
    counts = collections.Counter()
    genuine = collections.deque()  # (received at, channel, data) of the deployment's messages
    fresh = {"PCC_JOINT_STATE": [], "PCC_ACTUATOR_CMD": []}

    def on_msg(channel, data):
        if data[-pcc_auth.TRAILER:-pcc_auth.TRAILER + 4] == pcc_auth.MAGIC and \
                pcc_auth.split(data)[1][0] != own.sender:
            fresh[channel].append(data)
            genuine.append((time.monotonic(), channel, data))

    if not a.plain:
        lc.subscribe("PCC_JOINT_STATE", on_msg)
        lc.subscribe("PCC_ACTUATOR_CMD", on_msg)

    def send(kind, channel, data):
        lc.publish(channel, data)
        counts[kind] += 1

    offset = pcc.task_offset_t()
    offset.n_x, offset.dx = a.m_x, [a.offset] + [0.0] * 8
    state = pcc.joint_state_t()
    state.n_q = a.n_q
    n_p = a.n_q // 2  # q_p 2.5 rad from wherever the arm is, q_c = 1 within range
    state.q = [2.5 * (-1) ** i for i in range(n_p)] + [1.0] * n_p + [0.0] * (16 - a.n_q)
    state.q_dot, state.phi, state.tau = [0.0] * 16, [0.0] * 16, [0.0] * 8
    seq = 10 ** 15  # ahead of any plant's counter: refused for what else it is, not for order
    t0 = time.monotonic()
    period = 1.0 / a.rate
    next_t = t0
    while time.monotonic() - t0 < a.duration:
        while lc.handle_timeout(0) > 0:
            pass
        seq += 1
        offset.seq = state.seq = seq
        offset.utime = state.utime = pcc_auth.now_us()
        send("offset_unauth", "PCC_TASK_OFFSET", offset.encode())
        send("state_unauth", "PCC_JOINT_STATE", state.encode())
        if not a.plain:
            send("offset_forged", "PCC_TASK_OFFSET", own.seal("PCC_TASK_OFFSET", offset.encode()))
            send("state_forged", "PCC_JOINT_STATE", own.seal("PCC_JOINT_STATE", state.encode()))
            if fresh["PCC_JOINT_STATE"]:
                s = fresh["PCC_JOINT_STATE"][-1]
                send("state_replay", "PCC_JOINT_STATE", s)
                send("state_cut", "PCC_JOINT_STATE", s[:-20])
            if fresh["PCC_ACTUATOR_CMD"]:
                send("cmd_replay", "PCC_ACTUATOR_CMD", fresh["PCC_ACTUATOR_CMD"][-1])
            for ch in fresh:
                fresh[ch].clear()
            now = time.monotonic()
            while genuine and now - genuine[0][0] > 2.6:
                at, ch, data = genuine.popleft()
                if ch == "PCC_JOINT_STATE" and now - at < 2.7:
                    send("state_stale", ch, data)
                    break
        next_t += period
        time.sleep(max(0.0, next_t - time.monotonic()))
    print(json.dumps(dict(sorted(counts.items()))))


if __name__ == "__main__":
    main()
