#!/usr/bin/env python3
"""Publishes a task offset to pcc-rt (pcc.task_offset_t on PCC_TASK_OFFSET, docs/runtime.md):
a ramp from zero to DX over --ramp seconds at --rate Hz, held for --hold seconds, then cleared
the same way; sealed with --auth-key (HMAC-SHA256, docs/security.md) for a runtime that
authenticates. The runtime refuses an offset beyond its arm file's runtime.input_limits
(magnitude and change per tick), so the ramp must respect them.

usage: pcc_offset.py --dx 0.002,0[,...] [--m-x 5] [--ramp 0.5] [--hold 1] [--rate 100]
                     [--auth-key FILE] [--lcm-url URL]
"""
import argparse
import os
import sys
import time

import lcm

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import lcmlog  # noqa: E402
import pcc_auth  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dx", required=True, help="position offset, comma separated (task units, L)")
    ap.add_argument("--m-x", type=int, default=5, help="the plan's m_x (5 for particle coordinates)")
    ap.add_argument("--ramp", type=float, default=0.5, help="seconds from 0 to DX and back (default 0.5)")
    ap.add_argument("--hold", type=float, default=1.0, help="seconds at DX (default 1)")
    ap.add_argument("--rate", type=float, default=100.0, help="messages per second (default 100)")
    ap.add_argument("--auth-key", help="key file (pcc-keygen hmac) of an authenticating runtime")
    ap.add_argument("--lcm-url", default=None)
    a = ap.parse_args(argv)
    try:
        dx = [float(v) for v in a.dx.split(",")]
    except ValueError:
        print(f"pcc_offset: --dx: comma separated numbers, got '{a.dx}'", file=sys.stderr)
        return 2
    if not 1 <= len(dx) <= min(3, a.m_x) or not all(map(lambda v: abs(v) < float("inf"), dx)):
        print(f"pcc_offset: --dx: 1 to {min(3, a.m_x)} finite numbers, got '{a.dx}'", file=sys.stderr)
        return 2
    if not (a.rate > 0 and a.ramp >= 0 and a.hold >= 0):
        print("pcc_offset: --rate > 0, --ramp and --hold >= 0 expected", file=sys.stderr)
        return 2
    sealer = None
    if a.auth_key:
        try:
            sealer = pcc_auth.Sealer(pcc_auth.read_key(a.auth_key))
        except (OSError, pcc_auth.AuthError) as e:
            print(f"pcc_offset: --auth-key: {e}", file=sys.stderr)
            return 2
    pcc = lcmlog.load_types()
    lc = lcm.LCM(a.lcm_url) if a.lcm_url else lcm.LCM()
    msg = pcc.task_offset_t()
    msg.n_x = a.m_x
    seq, sent = time.time_ns() // 1000, 0
    steps = max(1, round(a.ramp * a.rate))
    profile = [k / steps for k in range(1, steps + 1)] + [1.0] * round(a.hold * a.rate) + \
              [1.0 - k / steps for k in range(1, steps + 1)]
    t0 = time.monotonic()
    for i, f in enumerate(profile):
        seq += 1
        msg.seq, msg.utime = seq, time.time_ns() // 1000
        msg.dx = [f * v for v in dx] + [0.0] * (9 - len(dx))
        if i == len(profile) - 1:
            msg.n_x = 0  # cleared at the end
        data = msg.encode()
        lc.publish("PCC_TASK_OFFSET", sealer.seal("PCC_TASK_OFFSET", data) if sealer else data)
        sent += 1
        time.sleep(max(0.0, t0 + (i + 1) / a.rate - time.monotonic()))
    print(f"pcc_offset: {sent} offsets sent, peak {a.dx}{', authenticated' if sealer else ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
