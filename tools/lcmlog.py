#!/usr/bin/env python3
"""LCM event logs of pcc, read and written with the lcm package's EventLog and decoded with the
message types lcm-gen -p generates at build time (BUILD/lcm_types/python, package pcc).

What LCM leaves to us: its reader skips junk to the next sync word and stops quietly (or with a
line of its own on stderr) at a damaged event, so the framing is checked here and the damage
named in one line; a message must be exactly one of its type; and the plan file's checks
(docs/plan_format.md): header first, knots in order each with its own CRC, count and CRC over
all knots as the header says. The plan at every tick is pcc-rt's to compute (plan_samples).

usage: lcmlog.py LOG [--build DIR] [--channel NAME] [--summary] [--auth-key FILE [--auth-window S]]

With --auth-key every message is first checked as a receiver with that key would, at the time
the logger received it (docs/security.md); a refused one is counted by reason, not decoded.
"""
import argparse
import contextlib
import io
import json
import math
import os
import struct
import subprocess
import sys
import tempfile
import zlib

import lcm

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pcc_auth  # noqa: E402  (beside this file)

SYNC = 0xEDA1DA01
EVENT_HEADER = struct.Struct(">Iqqii")  # sync, event number, timestamp, channel len, data len
MAX_CHANNEL = 255
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class LcmLogError(Exception):
    """Bad log, bad message or missing bindings; str() is one line."""


def build_dir(build=None):
    """The build directory: the one given, else $PCC_BUILD_DIR, else build/ of the repository."""
    return os.path.abspath(build or os.environ.get("PCC_BUILD_DIR") or os.path.join(REPO, "build"))


def load_types(build=None):
    """The generated package pcc of the build directory (lcm_types/CMakeLists.txt)."""
    path = os.path.join(build_dir(build), "lcm_types", "python")
    if not os.path.isfile(os.path.join(path, "pcc", "__init__.py")):
        raise LcmLogError(f"{path}: no generated message types (build the project first: make)")
    if path not in sys.path:
        sys.path.insert(0, path)
    import pcc

    where = os.path.dirname(os.path.dirname(os.path.abspath(pcc.__file__)))
    if where != path:
        raise LcmLogError(f"message types already loaded from {where}, not {path}")
    return pcc


def state_names(status_t):
    """{value: name} of the runtime's supervisor states: the STATE_* constants of the generated
    rt_status_t."""
    return {v: k[len("STATE_"):] for k, v in vars(status_t).items() if k.startswith("STATE_")}


def type_name(cls):
    # lcm-gen -p puts each type in the module PACKAGE.TYPE
    return cls.__module__


def fingerprint(cls):
    return int.from_bytes(cls._get_packed_fingerprint(), "big")


def message_types(pcc):
    """{fingerprint: class} of every type of the generated package."""
    return {fingerprint(c): c for c in vars(pcc).values()
            if isinstance(c, type) and hasattr(c, "_get_packed_fingerprint")}


def decode(cls, data):
    """data as one message of cls: the fingerprint first, nothing missing, nothing after it but
    an authentication trailer (docs/security.md; not verified here: pcc_auth.Opener does)."""
    name = type_name(cls)
    if len(data) < 8:
        raise LcmLogError(f"{name}: {len(data)} bytes, too short for a fingerprint")
    fp = int.from_bytes(data[:8], "big")
    if fp != fingerprint(cls):
        raise LcmLogError(f"{name}: fingerprint {fp:#018x}, expected {fingerprint(cls):#018x}")
    buf = io.BytesIO(data)
    try:
        msg = cls.decode(buf)
    except (struct.error, ValueError):
        raise LcmLogError(f"{name}: truncated, {len(data)} bytes") from None
    after = len(data) - buf.tell()
    if after == pcc_auth.TRAILER and pcc_auth.split(data)[1] is not None:
        return msg
    if after != 0:
        raise LcmLogError(f"{name}: {after} bytes after the message")
    return msg


def decode_any(data, types):
    """(class, message) by the fingerprint, types as message_types() gives them."""
    if len(data) < 8:
        raise LcmLogError(f"message of {len(data)} bytes, too short for a fingerprint")
    fp = int.from_bytes(data[:8], "big")
    cls = types.get(fp)
    if cls is None:
        raise LcmLogError(f"no message type has the fingerprint {fp:#018x}")
    return cls, decode(cls, data)


def fields(msg):
    """The message's fields as a dict (no constants)."""
    return {k: getattr(msg, k) for k in msg.__slots__}


@contextlib.contextmanager
def _c_stderr_muted():
    """LCM's C reader prints its own line on stderr at a damaged event; ours is the one line."""
    sys.stderr.flush()
    saved = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 2)
    os.close(null)
    try:
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _damage(path, pos, n):
    """What is wrong with the log from event n at byte pos on, where LCM's reader stopped: that
    event, or the next one (LCM refuses an event whose successor has a bad sync word)."""
    with open(path, "rb") as f:
        f.seek(pos)
        buf = f.read()
    at = 0
    for k in range(2):
        where = f"{path}: event {n + k} at byte {pos + at}"
        if len(buf) - at < EVENT_HEADER.size:
            return f"{where}: truncated, {len(buf) - at} of {EVENT_HEADER.size} header bytes"
        sync, _, _, clen, dlen = EVENT_HEADER.unpack_from(buf, at)
        if sync != SYNC:
            return f"{where}: sync word {sync:#010x}, expected {SYNC:#010x}"
        if not 0 < clen <= MAX_CHANNEL:
            return f"{where}: channel length {clen} outside 1..{MAX_CHANNEL}"
        if dlen < 0:
            return f"{where}: data length {dlen} is negative"
        body = at + EVENT_HEADER.size
        if body + clen + dlen > len(buf):
            return f"{where}: truncated, {clen + dlen} bytes of channel and data, {len(buf) - body} left"
        channel = buf[body:body + clen]
        if not channel.isascii():
            return f"{where}: channel name is not ASCII"
        if not channel.decode().isprintable():
            return f"{where}: channel name {channel.decode()!r} is not printable"
        at = body + clen + dlen
        if at == len(buf):
            break
    return f"{path}: event {n} at byte {pos}: not readable by LCM's log reader"


def read_log(path):
    """Every event of an LCM log as lcm.Event, each with its byte offset in .offset;
    LcmLogError on the first bad one."""
    path = str(path)
    events, pos = [], 0
    try:
        with _c_stderr_muted():
            log = lcm.EventLog(path, "r")
            try:
                size = log.size()
                while True:
                    try:
                        ev = log.read_next_event()
                    except UnicodeDecodeError:  # a channel name that is not UTF-8
                        break
                    if ev is None:
                        break
                    end = pos + EVENT_HEADER.size + len(ev.channel.encode()) + len(ev.data)
                    # the reader skipped bytes before the event, or the channel breaks our rules
                    if log.tell() != end or not (len(ev.channel) <= MAX_CHANNEL and ev.channel.isascii()
                                                 and ev.channel.isprintable()):
                        break
                    ev.offset = pos
                    events.append(ev)
                    pos = end
            finally:
                log.close()
        if pos != size:
            raise LcmLogError(_damage(path, pos, len(events)))
    except OSError as e:
        raise LcmLogError(f"{path}: cannot read ({e.strerror or e})") from None
    return events


def write_atomic(path, data):
    """Writes bytes to path through a temporary file in the same directory and a rename, so
    readers see the old file or the whole new one, never a part."""
    def write(tmp):
        with open(tmp, "wb") as f:
            f.write(data)
    _replace(path, write)


def write_log(path, events):
    """Events (anything with timestamp, channel, data) as an LCM log, as write_atomic writes;
    LCM's writer numbers them again from 0."""
    def write(tmp):
        log = lcm.EventLog(tmp, "w", overwrite=True)
        try:
            for ev in events:
                log.write_event(ev.timestamp, ev.channel, bytes(ev.data))
        finally:
            log.close()
    _replace(str(path), write)


def _replace(path, write):
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=d)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def decode_events(events, channels):
    """{channel: [(event, message)]} for the channels given as {channel: class}; a message that
    does not decode as its channel's type is an error. Other channels are counted only."""
    out = {ch: [] for ch in channels}
    other = {}
    for ev in events:
        cls = channels.get(ev.channel)
        if cls is None:
            other[ev.channel] = other.get(ev.channel, 0) + 1
            continue
        try:
            out[ev.channel].append((ev, decode(cls, ev.data)))
        except LcmLogError as e:
            raise LcmLogError(f"event {ev.eventnum} at byte {ev.offset} on {ev.channel}: {e}") from None
    return out, other


def c_string(values):
    """An int8_t/byte array holding a NUL-padded ASCII name, as str."""
    raw = bytes(v & 0xFF for v in values) if not isinstance(values, (bytes, bytearray)) else bytes(values)
    return raw.split(b"\0", 1)[0].decode("ascii", "replace")


def _read_header(path, events, head_t):
    """The plan's first event as its header: on PCC_PLAN_HEADER, of the format version we read."""
    if not events:
        raise LcmLogError(f"{path}: empty, no plan header")
    if events[0].channel != "PCC_PLAN_HEADER":
        raise LcmLogError(f"{path}: first event on {events[0].channel}, expected PCC_PLAN_HEADER")
    try:
        header = decode(head_t, events[0].data)
    except LcmLogError as e:
        raise LcmLogError(f"{path}: header: {e}") from None
    if header.format_version != head_t.FORMAT_VERSION:
        raise LcmLogError(f"{path}: format version {header.format_version}, expected {head_t.FORMAT_VERSION}")
    return header


def _read_knot(path, k, ev, knot_t, n_v):
    """Event ev as knot k: its own CRC first (a damaged knot says so, whatever field the damage
    hit), then its index and size."""
    if ev.channel != "PCC_PLAN_KNOT":
        raise LcmLogError(f"{path}: event {ev.eventnum} on {ev.channel}, expected PCC_PLAN_KNOT")
    try:
        knot = decode(knot_t, ev.data)
    except LcmLogError as e:
        raise LcmLogError(f"{path}: knot {k}: {e}") from None
    # the CRC covers the encoding before its own 4 bytes, the fingerprint included
    if zlib.crc32(ev.data[:-4]) != knot.crc32 & 0xFFFFFFFF:
        raise LcmLogError(f"{path}: knot {k}: its CRC does not match (damaged)")
    if knot.index != k:
        raise LcmLogError(f"{path}: gap: knot {knot.index} where {k} was due")
    if knot.n_v != n_v:
        raise LcmLogError(f"{path}: knot {k}: {knot.n_v} values, expected {n_v} (3 (n_q + m_x))")
    return knot


def read_plan(path, pcc=None):
    """A plan file (docs/plan_format.md): (header, [knots]) after the format's checks: header
    first, format version, a signed plan's signature (kept, not verified, as header.signature),
    then only knots, each with its own CRC, indices without gap, s from
    0 strictly increasing to s_end, the count and the CRC over all knots as the header says."""
    pcc = pcc or load_types()
    events = read_log(path)
    header = _read_header(path, events, pcc.plan_header_t)
    n_v = 3 * (header.n_q + header.m_x)
    knots, crc, s_prev = [], 0, None
    first = 1
    if len(events) > 1 and events[1].channel == "PCC_PLAN_SIGNATURE":
        try:
            header.signature = decode(pcc.plan_signature_t, events[1].data)
        except LcmLogError as e:
            raise LcmLogError(f"{path}: signature: {e}") from None
        first = 2
    for k, ev in enumerate(events[first:]):
        knot = _read_knot(path, k, ev, pcc.plan_knot_t, n_v)
        last = k == header.knot_count - 1
        if (k == 0 and knot.s != 0.0) or (k > 0 and not knot.s > s_prev) or (last and knot.s != header.s_end):
            raise LcmLogError(f"{path}: knot {k} at s = {knot.s!r}: expected 0 first, increasing, "
                              f"{header.s_end!r} last")
        crc = zlib.crc32(ev.data, crc)
        s_prev = knot.s
        knots.append(knot)
    if len(knots) != header.knot_count:
        raise LcmLogError(f"{path}: {len(knots)} knots, the header says {header.knot_count}")
    if crc != header.knots_crc32 & 0xFFFFFFFF:
        raise LcmLogError(f"{path}: CRC of the knots is {crc:08x}, the header says "
                          f"{header.knots_crc32 & 0xFFFFFFFF:08x}")
    return header, knots


def knot_values(header, knot):
    """A knot's v unpacked with the plan's n_q and m_x: (q, dq/ds, d2q/ds2, x, dx/ds, d2x/ds2)."""
    n, m, v = header.n_q, header.m_x, list(knot.v)
    return tuple(v[i * n:(i + 1) * n] for i in range(3)) + tuple(v[3 * n + i * m:3 * n + (i + 1) * m]
                                                              for i in range(3))


class PlanSample:
    """The plan at one runtime tick, as pcc-rt plays it (pcc-rt --plan-samples): tick, tau (s),
    s (passes), t (in the pass), and tuples q, q_dot, q_ddot (n_q), x, x_dot (m_x), phi = h(q)."""
    __slots__ = ("tick", "tau", "s", "t", "q", "q_dot", "q_ddot", "x", "x_dot", "phi")

    def __init__(self, **values):
        for k, v in values.items():
            setattr(self, k, v)


# --plan-samples' column groups: prefix of the column name -> PlanSample field
_SAMPLE_GROUPS = (("q_", "q"), ("qd_", "q_dot"), ("qdd_", "q_ddot"), ("x_", "x"), ("xd_", "x_dot"),
                  ("phi_", "phi"))


def _sample_columns(names):
    """{field: [column indices]} of the CSV header pcc-rt writes."""
    cols = {f: [i for i, c in enumerate(names) if c.startswith(prefix)] for prefix, f in _SAMPLE_GROUPS}
    cols.update({f: names.index(f) for f in ("tick", "tau", "s", "t")})
    return cols


def _parse_samples(path):
    """PlanSample per line of a --plan-samples CSV."""
    with open(path) as f:
        names = f.readline().strip().split(",")
        cols = _sample_columns(names)
        out = []
        for line in f:
            v = [float(x) for x in line.split(",")]
            fields = {g: tuple(v[i] for i in idx) for g, idx in cols.items() if isinstance(idx, list)}
            out.append(PlanSample(tick=int(v[cols["tick"]]), tau=v[cols["tau"]], s=v[cols["s"]],
                                  t=v[cols["t"]], **fields))
    return out


def plan_samples(path, arm, build=None, turns=None, header=None):
    """The plan at every tick as the runtime plays it: [PlanSample], from `pcc-rt --plan PATH
    --arm ARM --plan-samples` of the build directory (the time law and the Hermite interpolant are
    the runtime's own, not redone here). turns: passes of a periodic plan (default the plan's).
    header: the plan's, if already read (else read_plan reads it, for its format checks and the
    tick). A refusal of pcc-rt is an LcmLogError with its line."""
    if header is None:
        header, _ = read_plan(path, load_types(build))
    rt = os.path.join(build_dir(build), "bin", "pcc-rt")
    if not os.access(rt, os.X_OK):
        raise LcmLogError(f"{rt}: not built (build the project first: make)")
    with tempfile.TemporaryDirectory(prefix="pcc_plan_samples.") as d:
        out = os.path.join(d, "samples.csv")
        # the feedforward does not change the plan; static keeps pcc-rt's warning about a
        # moving start (dynamic feedforward only) off stderr
        cmd = [rt, "--plan", str(path), "--arm", str(arm), "--rate", repr(1e6 / header.dt_us),
               "--feedforward", "static", "--plan-samples", out]
        if turns is not None:
            cmd += ["--turns", str(turns)]
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        except (OSError, subprocess.TimeoutExpired) as e:
            raise LcmLogError(f"{rt}: cannot run ({e})") from None
        if p.returncode != 0:
            lines = p.stderr.strip().splitlines()
            raise LcmLogError(lines[-1] if lines else f"pcc-rt: exit status {p.returncode}, no message")
        return _parse_samples(out)


def _jsonable(v):
    if isinstance(v, bytes):
        return list(v)
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)
    return v


def authenticate(events, key, window_us=None):
    """Each event checked as one receiver holding key and subscribed to every channel would take
    it, in log order, with the event's timestamp as the receiver's clock: [(event, payload or
    None, reason)] with reason "taken" or pcc_auth's refusal ("forged", "replayed", ...)."""
    op, out = pcc_auth.Opener(key, window_us or pcc_auth.WINDOW_US), []
    for ev in events:
        try:
            out.append((ev, op.open(ev.channel, ev.data, now=ev.timestamp), "taken"))
        except pcc_auth.AuthError as e:
            out.append((ev, None, e.reason))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log")
    ap.add_argument("--build", help="build directory with the generated message types "
                    "(default: $PCC_BUILD_DIR, else build/)")
    ap.add_argument("--channel", help="only this channel")
    ap.add_argument("--summary", action="store_true", help="events per channel and type only")
    ap.add_argument("--auth-key", help="check every message with this key file (pcc-hmac-sha256)")
    ap.add_argument("--auth-window", type=float, default=2.0, help="with --auth-key: freshness window, s")
    args = ap.parse_args(argv)
    try:
        types = message_types(load_types(args.build))
        counts = {}
        events = [ev for ev in read_log(args.log) if not args.channel or ev.channel == args.channel]
        checked = [(ev, ev.data, "") for ev in events]
        if args.auth_key:
            try:
                key = pcc_auth.read_key(args.auth_key)
            except (OSError, pcc_auth.AuthError) as e:
                raise LcmLogError(f"--auth-key: {e}") from None
            checked = authenticate(events, key, int(args.auth_window * 1e6))
        for ev, data, reason in checked:
            if data is None:
                key = (ev.channel, f"refused: {reason}")
                counts[key] = counts.get(key, 0) + 1
                if not args.summary:
                    print(json.dumps({"event": ev.eventnum, "timestamp": ev.timestamp, "channel": ev.channel,
                                      "refused": reason}))
                continue
            ev.data = data
            try:
                cls, msg = decode_any(ev.data, types)
            except LcmLogError as e:
                raise LcmLogError(f"{args.log}: event {ev.eventnum} on {ev.channel}: {e}") from None
            if args.summary:
                key = (ev.channel, type_name(cls))
                counts[key] = counts.get(key, 0) + 1
            else:
                print(json.dumps({"event": ev.eventnum, "timestamp": ev.timestamp, "channel": ev.channel,
                                  "type": type_name(cls),
                                  "message": {k: _jsonable(v) for k, v in fields(msg).items()}}))
        for (ch, tn), c in sorted(counts.items()):
            print(f"{ch} {tn} {c}")
    except LcmLogError as e:
        print(f"lcmlog: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
