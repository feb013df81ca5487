#!/usr/bin/env python3
"""Small plan files for the fuzz corpus (make_seeds.sh), from plans pcc-plan wrote.

  plan_seeds.py thin IN OUT N        every k-th knot of IN, N in all (the first and the last
                                     kept, so a periodic pass still closes): indices, each
                                     knot's own CRC, the header's count and knots CRC rewritten
  plan_seeds.py arm-name IN OUT NAME IN with the header's arm name replaced (\\n allowed)
  plan_seeds.py channel IN OUT NAME  IN with its second event moved to channel NAME

Messages are decoded and encoded with the lcm-gen Python types of the build
(BUILD/lcm_types/python, found through PCC_BUILD_DIR as tools/lcmlog.py finds them).
"""
import os
import sys
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import lcm  # noqa: E402
import lcmlog  # noqa: E402


def signed32(v):
    return v - (1 << 32) if v >= 1 << 31 else v


def read(path):
    return [(ev.timestamp, ev.channel, ev.data) for ev in lcm.EventLog(path, "r")]


def write(path, events):
    log = lcm.EventLog(path, "w", overwrite=True)
    for utime, channel, data in events:
        log.write_event(utime, channel, data)
    log.close()


def knot_bytes(pcc, knot):
    """A knot encoded with its own CRC over the bytes before that field."""
    knot.crc32 = 0
    body = knot.encode()[:-4]
    knot.crc32 = signed32(zlib.crc32(body))
    return knot.encode()


def thin(pcc, events, count):
    header = pcc.plan_header_t.decode(events[0][2])
    knots = events[1:]
    step = (len(knots) - 1) // (count - 1)
    keep = [knots[i * step] for i in range(count - 1)] + [knots[-1]]
    out, crc = [], 0
    for i, (utime, channel, data) in enumerate(keep):
        k = pcc.plan_knot_t.decode(data)
        k.index = i
        b = knot_bytes(pcc, k)
        crc = zlib.crc32(b, crc)
        out.append((utime, channel, b))
    header.knot_count = count
    header.knots_crc32 = signed32(crc)
    return [(events[0][0], events[0][1], header.encode())] + out


def arm_name(pcc, events, name):
    header = pcc.plan_header_t.decode(events[0][2])
    raw = name.encode()[:32]
    header.arm_name = list(raw + bytes(32 - len(raw)))
    return [(events[0][0], events[0][1], header.encode())] + events[1:]


def main(argv):
    mode, src, dst, arg = argv[1:5]
    pcc = lcmlog.load_types()
    events = read(src)
    if mode == "thin":
        events = thin(pcc, events, int(arg))
    elif mode == "arm-name":
        events = arm_name(pcc, events, arg.replace("\\n", "\n"))
    elif mode == "channel":
        events[1] = (events[1][0], arg.replace("\\n", "\n"), events[1][2])
    else:
        sys.exit(f"plan_seeds.py: unknown mode {mode}")
    write(dst, events)


if __name__ == "__main__":
    main(sys.argv)
