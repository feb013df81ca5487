#!/usr/bin/env python3
"""Writes the DBC files of the CAN protocol (docs/can.md) from its layout: can/pcc.dbc (classic
CAN, any arm up to 8 joints) and can/pcc_fd_3r.dbc, can/pcc_fd_5r.dbc (CAN FD, whose frames are
as long as the arm's joints need, so one file per number of joints; --fd-joints N --out FILE for
another), and can/pcc_fd_3r_secoc.dbc, can/pcc_fd_5r_secoc.dbc (the authenticated FD layout:
SYNC and STATE end in the freshness value's low 32 bits and a MAC of 64 bits; --secoc with
--fd-joints for another size, 1..6). The C codec is firmware/can/pcc_can_codec.c; tests/test_can_dbc.py holds the two to
each other. --check compares the shipped files instead of writing and fails on a difference."""
import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import lcmlog  # noqa: E402

MAX_JOINTS = 8
NODE_RT = 0x7F
NODE_ARM = 1

NMT = {0: "boot-up", 4: "stopped", 5: "operational", 127: "pre-operational"}
STATE = {}  # supervisor states: pcc.rt_status_t's STATE_* of the build's generated types (main)
EMCY = {0x0000: "error reset", 0x1000: "generic", 0x2310: "motor over-current",
        0x4210: "over-temperature", 0x5000: "hardware", 0x7305: "position sensor",
        0x8110: "CAN overrun", 0x8130: "heartbeat timeout", 0x8210: "wrong frame length",
        0x8611: "following error", 0xFF01: "command out of range", 0xFF02: "bad checksum",
        0xFF03: "bad sequence"}


def num(x):
    return format(x, ".17g")


class Field:
    """A fixed-point position field: bits wide, LSB 2^-shift rad."""

    def __init__(self, bits, signed, shift):
        self.bits, self.signed, self.shift = bits, signed, shift
        self.lsb = 2.0 ** -shift
        lo = -(1 << (bits - 1)) if signed else 0
        hi = (1 << (bits - 1)) - 1 if signed else (1 << bits) - 1
        self.min, self.max = lo * self.lsb, hi * self.lsb

    def describe(self):
        return (f"LSB 2^-{self.shift} rad; range [{num(self.min)}, {num(self.max)}] rad; "
                f"quantization error at most LSB/2 = {self.lsb / 2:.3g} rad. The encoder "
                f"refuses values outside the range or not finite, never wraps or saturates.")


FIELDS = {
    "classic": {"angle": Field(17, True, 13), "vsa": Field(16, False, 15)},
    "fd": {"angle": Field(20, True, 16), "vsa": Field(20, False, 19)},
}


class Signal:
    def __init__(self, name, start, bits, signed=False, field=None, comment="", unit="",
                 values=None):
        self.name, self.start, self.bits, self.signed = name, start, bits, signed
        self.field, self.comment, self.unit, self.values = field, comment, unit, values

    def line(self, receivers):
        if self.field:
            f = self.field
            scale = f"({num(f.lsb)},0) [{num(f.min)}|{num(f.max)}]"
        else:
            hi = (1 << self.bits) - 1
            scale = f"(1,0) [0|{hi}]"
        sign = "-" if self.signed else "+"
        return (f' SG_ {self.name} : {self.start}|{self.bits}@1{sign} {scale} "{self.unit}" '
                f"{','.join(receivers)}")


class Message:
    def __init__(self, frame_id, name, length, sender, receivers, comment, fd=False, cycle_ms=0):
        self.id, self.name, self.length, self.sender = frame_id, name, length, sender
        self.receivers, self.comment, self.fd, self.cycle_ms = receivers, comment, fd, cycle_ms
        self.signals = []


def e2e(fd, counter_means):
    if fd:
        return [Signal("crc", 0, 16, comment="CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no "
                       "xor-out, not reflected) over [id & 0xFF, id >> 8, len, bytes 2..len-1], "
                       "little-endian."),
                Signal("counter", 16, 8, comment=counter_means + " modulo 256.")]
    return [Signal("crc", 0, 8, comment="CRC-8/AUTOSAR (poly 0x2F, init 0xFF, xor-out 0xFF, "
                   "not reflected) over [id & 0xFF, id >> 8, len, bytes 1..len-1]."),
            Signal("counter", 8, 4, comment=counter_means + " modulo 16.")]


TICK = "Runtime tick"
SAMPLE = "Plant sample (the tick of the SYNC it answers)"


def position(name, start, field, what):
    return Signal(name, start, field.bits, field.signed, field, f"{what}. {field.describe()}",
                  "rad")


def status_messages(plant_nodes, all_nodes):
    """Heartbeats and emergencies of the runtime and of every plant node (classic frames)."""
    out = []
    for node, who in [(NODE_RT, "RT")] + plant_nodes:
        others = [n for n in all_nodes if n != who]
        hb = Message(0x700 + node, f"HEARTBEAT_{who}", 4, who, others,
                     f"Heartbeat of node {node} ({who}), every 100 ms and at once when its NMT "
                     "or supervisor state changes. A consumer that hears none for 250 ms, or "
                     "sees it leave NMT operational with state INIT or RUN, leads to HOLD.",
                     cycle_ms=100)
        hb.signals = e2e(False, "Count of this node's heartbeats") + [
            Signal("state", 12, 4, comment="Supervisor (drive) state, as pcc.rt_status_t.",
                   values=STATE),
            Signal("nmt", 16, 8, comment="CANopen NMT state.", values=NMT),
            Signal("reason", 24, 8, comment="Reason of the last HOLD or FAULT "
                   "(pcc_sup_reason_t), 0 none.")]
        em = Message(0x080 + node, f"EMCY_{who}", 8, who, others,
                     f"Emergency of node {node} ({who}): sent when an error occurs and with "
                     "code 0 (error reset) when it clears; at most one per 100 ms (inhibit "
                     "time). Any code but 0 leads the receiving supervisor to HOLD.")
        em.signals = e2e(False, "Count of this node's emergencies") + [
            Signal("joint", 12, 4, comment="Joint 1..8 the error concerns, 0 the node."),
            Signal("code", 16, 16, comment="Error code (CANopen where one fits).",
                   values=EMCY),
            Signal("reg", 32, 8, comment="CANopen error register (object 0x1001): bit 0 "
                   "generic, 1 current, 2 voltage, 3 temperature, 4 communication, 7 "
                   "manufacturer."),
            Signal("info", 40, 16, comment="Code specific detail.")]
        out += [hb, em]
    return out


def classic():
    f = FIELDS["classic"]
    joints = [f"J{j}" for j in range(1, MAX_JOINTS + 1)]
    nodes = ["RT"] + joints
    msgs = []
    blocks = 2 * ((MAX_JOINTS + 2) // 3)
    for b in range(blocks):
        vsa = b % 2 == 1
        first = (b // 2) * 3
        js = range(first + 1, min(first + 3, MAX_JOINTS) + 1)
        kind = "c" if vsa else "p"
        if b == 0:
            m = Message(0x080, "SYNC", 8, "RT", joints,
                        "SYNC: marks the runtime's tick and carries command block 0, the "
                        "primary position commands of joints 1..3. Every 1 ms (the tick).",
                        cycle_ms=1)
        else:
            m = Message(0x200 + b, f"CMD_{kind.upper()}_{js[0]}_{js[-1]}", 8, "RT", joints,
                        f"Command block {b}: {'VSA' if vsa else 'primary'} position commands "
                        f"of joints {js[0]}..{js[-1]}, same tick as the SYNC with the same "
                        "counter. Sent only by arms with these joints.", cycle_ms=1)
        m.signals = e2e(False, TICK)
        fld = f["vsa" if vsa else "angle"]
        for k, j in enumerate(js):
            what = ("VSA" if vsa else "Primary") + f" actuator position command of joint {j}"
            m.signals.append(position(f"phi_{kind}{j}", 12 + fld.bits * k, fld, what))
        msgs.append(m)
    for j in range(1, MAX_JOINTS + 1):
        m = Message(0x180 + j, f"STATE_J{j}", 8, f"J{j}", ["RT"],
                    f"State of joint {j}, sampled at the SYNC. The runtime derives q_c = "
                    "q_c(phi_c) (the VSA profile), tau = (phi_p - q_p) / q_c and q_dot by the "
                    "difference to the previous sample.", cycle_ms=1)
        a, v = f["angle"], f["vsa"]
        m.signals = e2e(False, SAMPLE) + [
            position("q_p", 12, a, f"Link angle of joint {j}, relative to the previous link"),
            position("phi_p", 12 + a.bits, a, f"Primary actuator position of joint {j}"),
            position("phi_c", 12 + 2 * a.bits, v, f"VSA actuator position of joint {j}")]
        msgs.append(m)
    msgs += status_messages([(j, f"J{j}") for j in range(1, MAX_JOINTS + 1)], nodes)
    return nodes, msgs, ("pcc CAN protocol, classic CAN at 1 Mbit/s: one node per joint "
                         "(1..n_p), the runtime is node 127. docs/can.md.")


def fd_len(nbytes):
    return next(n for n in (8, 12, 16, 20, 24, 32, 48, 64) if nbytes <= n)


SECOC_BYTES = 12  # freshness 4 + MAC 8, at the end of the frame
SECOC_MAX_JOINTS = 6


def secoc_signals(length):
    at = 8 * (length - SECOC_BYTES)
    return [Signal("FRESHNESS", at, 32, comment="Freshness value, its low 32 bits: the sender's "
                   "64-bit count that only increases (max(last + 1, realtime clock in us)); the "
                   "receiver takes the smallest value above the last accepted one with these "
                   "bits, within 2^31."),
            Signal("MAC", at + 32, 64, comment="First 8 bytes of HMAC-SHA256(key, [id & 0xFF, "
                   "id >> 8, len, freshness (64 bits, little-endian), bytes 2.." +
                   str(length - SECOC_BYTES - 1) + "]), the bytes in frame order (decoded as a "
                   "little-endian integer). The CRC covers it.")]


def fd(n_p, secoc=False):
    f = FIELDS["fd"]
    nodes = ["RT", "ARM"]
    a, v = f["angle"], f["vsa"]
    extra = SECOC_BYTES if secoc else 0
    sync = Message(0x080, "SYNC", fd_len(3 + (40 * n_p + 7) // 8 + extra), "RT", ["ARM"],
                   f"SYNC with the whole command of the {n_p} joints, every 1 ms (the tick).",
                   fd=True, cycle_ms=1)
    sync.signals = e2e(True, TICK)
    for j in range(1, n_p + 1):
        at = 24 + 40 * (j - 1)
        sync.signals.append(position(f"phi_p{j}", at, a,
                                     f"Primary actuator position command of joint {j}"))
        sync.signals.append(position(f"phi_c{j}", at + 20, v,
                                     f"VSA actuator position command of joint {j}"))
    state = Message(0x180 + NODE_ARM, "STATE", fd_len(3 + (60 * n_p + 7) // 8 + extra), "ARM", ["RT"],
                    f"State of the {n_p} joints, sampled at the SYNC. The runtime derives q_c, "
                    "tau and q_dot as on classic CAN.", fd=True, cycle_ms=1)
    state.signals = e2e(True, SAMPLE)
    for j in range(1, n_p + 1):
        at = 24 + 60 * (j - 1)
        state.signals += [
            position(f"q_p{j}", at, a, f"Link angle of joint {j}, relative to the previous link"),
            position(f"phi_p{j}", at + 20, a, f"Primary actuator position of joint {j}"),
            position(f"phi_c{j}", at + 40, v, f"VSA actuator position of joint {j}")]
    auth = ""
    if secoc:
        for m in (sync, state):
            m.signals += secoc_signals(m.length)
            m.comment += (" Authenticated: freshness and MAC in the last 12 bytes, zero padding "
                          "before them.")
        auth = (" Authenticated layout (SecOC style): SYNC and STATE carry freshness and a "
                "truncated HMAC-SHA256; heartbeats and emergencies are not authenticated.")
    msgs = [sync, state] + status_messages([(NODE_ARM, "ARM")], nodes)
    return nodes, msgs, (f"pcc CAN protocol, CAN FD for {n_p} joints (1 Mbit/s arbitration, "
                         "data phase with bit-rate switch): one arm controller (node 1) and the "
                         "runtime (node 127), one FD frame per direction and tick." + auth +
                         " docs/can.md.")


def quote(text):
    return text.replace('"', "'")


def dbc(nodes, msgs, comment, is_fd):
    out = ['VERSION ""', "", "", "NS_ :", "\tCM_", "\tBA_DEF_", "\tBA_", "\tVAL_",
           "\tBA_DEF_DEF_", "", "BS_:", "", "BU_: " + " ".join(nodes), "", ""]
    for m in msgs:
        out.append(f"BO_ {m.id} {m.name}: {m.length} {m.sender}")
        out += [s.line(m.receivers) for s in m.signals]
        out.append("")
    out.append("")
    out.append(f'CM_ "{quote(comment)} Generated by tools/gen_can_dbc.py.";')
    for m in msgs:
        out.append(f'CM_ BO_ {m.id} "{quote(m.comment)}";')
        out += [f'CM_ SG_ {m.id} {s.name} "{quote(s.comment)}";' for s in m.signals if s.comment]
    formats = ",".join(['"StandardCAN"', '"ExtendedCAN"'] + ['"reserved"'] * 12 +
                       ['"StandardCAN_FD"', '"ExtendedCAN_FD"'])
    out += ['BA_DEF_ "BusType" STRING ;',
            'BA_DEF_ BO_ "GenMsgCycleTime" INT 0 65535;',
            f'BA_DEF_ BO_ "VFrameFormat" ENUM {formats};',
            'BA_DEF_DEF_ "BusType" "CAN";',
            'BA_DEF_DEF_ "GenMsgCycleTime" 0;',
            'BA_DEF_DEF_ "VFrameFormat" "StandardCAN";',
            f'BA_ "BusType" "{"CAN FD" if is_fd else "CAN"}";']
    for m in msgs:
        if m.cycle_ms:
            out.append(f'BA_ "GenMsgCycleTime" BO_ {m.id} {m.cycle_ms};')
        out.append(f'BA_ "VFrameFormat" BO_ {m.id} {14 if m.fd else 0};')
    for m in msgs:
        for s in m.signals:
            if s.values:
                pairs = " ".join(f'{k} "{v}"' for k, v in s.values.items())
                out.append(f"VAL_ {m.id} {s.name} {pairs} ;")
    return "\n".join(out) + "\n"


SHIPPED_FD = (3, 5)


def files():
    out = {ROOT / "can" / "pcc.dbc": dbc(*classic(), False)}
    for n in SHIPPED_FD:
        out[ROOT / "can" / f"pcc_fd_{n}r.dbc"] = dbc(*fd(n), True)
    for n in SHIPPED_FD:
        out[ROOT / "can" / f"pcc_fd_{n}r_secoc.dbc"] = dbc(*fd(n, secoc=True), True)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--check", action="store_true", help="compare the shipped files, do not write")
    p.add_argument("--fd-joints", type=int, help="write the CAN FD file of this many joints")
    p.add_argument("--out", type=Path, help="with --fd-joints: where")
    p.add_argument("--secoc", action="store_true", help="with --fd-joints: the authenticated layout")
    p.add_argument("--build", help="build directory with the generated message types "
                   "(default: $PCC_BUILD_DIR, else build/)")
    args = p.parse_args()
    try:
        STATE.update(lcmlog.state_names(lcmlog.load_types(args.build).rt_status_t))
    except lcmlog.LcmLogError as e:
        print(f"gen_can_dbc: {e}", file=sys.stderr)
        return 2
    if args.fd_joints is not None:
        top = SECOC_MAX_JOINTS if args.secoc else MAX_JOINTS
        if not 1 <= args.fd_joints <= top or args.out is None:
            p.error(f"--fd-joints takes 1..{top} and needs --out")
        args.out.write_text(dbc(*fd(args.fd_joints, args.secoc), True))
        return 0
    stale = []
    for path, text in files().items():
        if args.check:
            if not path.exists() or path.read_text() != text:
                stale.append(str(path.relative_to(ROOT)))
        else:
            path.parent.mkdir(exist_ok=True)
            path.write_text(text)
    if stale:
        print("gen_can_dbc: differs from the generator: " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
