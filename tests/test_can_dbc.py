"""The DBC files against the C codec (build/bin/pcc-can-codec): cantools loads them, decodes the
codec's frames to the same physical values within the stated quantization, and the codec
decodes the frames cantools encodes; checksums recomputed here with crccheck; authenticated FD
frames decode with the *_secoc.dbc files and their MAC (HMAC-SHA256 truncated) is recomputed
here with hmac/hashlib; the bus-load table of docs/can.md is what the codec's load model
computes."""
import hashlib
import hmac
import math
import os
import random
import re
import subprocess
import sys
from pathlib import Path

import cantools
import pytest
from crccheck.crc import Crc8Autosar, Crc16CcittFalse

ROOT = Path(__file__).resolve().parents[1]
BUILD = Path(os.environ.get("PCC_BUILD_DIR", ROOT / "build"))
CODEC = BUILD / "bin" / "pcc-can-codec"
CLASSIC = ROOT / "can" / "pcc.dbc"

# LSB of the angle (q_p, phi_p) and VSA (phi_c) fields, docs/can.md
LSB = {"classic": (2.0 ** -13, 2.0 ** -15), "fd": (2.0 ** -16, 2.0 ** -19)}
MOD = {"classic": 16, "fd": 256}


def fd_dbc(n, secoc=False):
    return ROOT / "can" / f"pcc_fd_{n}r{'_secoc' if secoc else ''}.dbc"


def codec(*args, ok=True):
    p = subprocess.run([str(CODEC), *map(str, args)], capture_output=True, text=True, timeout=60)
    if ok:
        assert p.returncode == 0, (args, p.stdout, p.stderr)
    return p


def frames(out):
    """cansend-syntax lines -> [(id, data, fd)]."""
    result = []
    for line in out.split():
        ident, _, rest = line.partition("#")
        fd = rest.startswith("#")
        result.append((int(ident, 16), bytes.fromhex(rest[2:] if fd else rest), fd))
    return result


def text(ident, data, fd):
    return f"{ident:03X}#" + ("#1" if fd else "") + data.hex().upper()


def crc_ok(ident, data, fd):
    head = bytes([ident & 0xFF, ident >> 8, len(data)])
    if fd:
        return int.from_bytes(data[:2], "little") == Crc16CcittFalse.calc(head + data[2:])
    return data[0] == Crc8Autosar.calc(head + data[1:])


def protect(ident, data, fd):
    """Writes the checksum into a frame cantools encoded with crc = 0."""
    data = bytearray(data)
    head = bytes([ident & 0xFF, ident >> 8, len(data)])
    if fd:
        data[:2] = Crc16CcittFalse.calc(head + bytes(data[2:])).to_bytes(2, "little")
    else:
        data[0] = Crc8Autosar.calc(head + bytes(data[1:]))
    return bytes(data)


def parse(line):
    return {k: v for k, v in (kv.split("=") for kv in line.split())}


def values(rng, mode, n):
    a, v = LSB[mode]
    angle = lambda: rng.uniform(-8.0, 8.0 - a)
    vsa = lambda: rng.uniform(0.0, 2.0 - v)
    return [angle() for _ in range(n)], [vsa() for _ in range(n)], [angle() for _ in range(n)]


def test_shipped_dbc_files_are_what_the_generator_writes():
    p = subprocess.run([sys.executable, ROOT / "tools" / "gen_can_dbc.py", "--check"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr


def test_every_message_and_signal_is_described():
    db = cantools.database.load_file(CLASSIC)
    ids = {m.frame_id for m in db.messages}
    assert ids == ({0x080} | set(range(0x201, 0x206)) | set(range(0x181, 0x189)) |
                   set(range(0x701, 0x709)) | {0x77F} | set(range(0x081, 0x089)) | {0x0FF})
    for path in [CLASSIC, fd_dbc(3), fd_dbc(5), fd_dbc(3, True), fd_dbc(5, True)]:
        db = cantools.database.load_file(path)
        for m in db.messages:
            assert m.comment, m.name
            for s in m.signals:
                assert s.comment, (m.name, s.name)
                if s.name.startswith(("q_p", "phi_")):
                    assert s.unit == "rad"
                    assert "LSB" in s.comment and "quantization" in s.comment
                    assert math.log2(s.scale) == int(math.log2(s.scale))
    for n, lens in [(3, (20, 32)), (5, (32, 48))]:
        db = cantools.database.load_file(fd_dbc(n))
        sync, state = db.get_message_by_frame_id(0x080), db.get_message_by_frame_id(0x181)
        assert (sync.length, state.length) == lens
        assert sync.is_fd and state.is_fd
        assert not db.get_message_by_frame_id(0x701).is_fd


CASES = [("classic", n, CLASSIC) for n in range(1, 9)] + [("fd", 3, fd_dbc(3)), ("fd", 5, fd_dbc(5))]


@pytest.mark.parametrize("mode,n,dbc", CASES)
def test_codec_frames_decode_with_cantools(mode, n, dbc):
    db = cantools.database.load_file(dbc)
    rng = random.Random(1000 + n)
    a, v = LSB[mode]
    for trial in range(8):
        phi_p, phi_c, q_p = values(rng, mode, n)
        tick = rng.randrange(0, 1 << 20)
        cmd = frames(codec("encode", "cmd", "--mode", mode, "--n", n, "--tick", tick,
                           "--phi", ",".join(map(repr, phi_p + phi_c))).stdout)
        got = {}
        for ident, data, fd in cmd:
            assert crc_ok(ident, data, fd)
            d = db.decode_message(ident, data, decode_choices=False)
            assert d["counter"] == tick % MOD[mode]
            got.update(d)
        for j in range(n):
            assert abs(got[f"phi_p{j + 1}"] - phi_p[j]) <= a / 2
            assert abs(got[f"phi_c{j + 1}"] - phi_c[j]) <= v / 2
        seq = rng.randrange(0, 1 << 20)
        state = frames(codec("encode", "state", "--mode", mode, "--n", n, "--seq", seq,
                             "--q-p", ",".join(map(repr, q_p)), "--phi-p",
                             ",".join(map(repr, phi_p)), "--phi-c", ",".join(map(repr, phi_c))).stdout)
        assert len(state) == (n if mode == "classic" else 1)
        for ident, data, fd in state:
            assert crc_ok(ident, data, fd)
            d = db.decode_message(ident, data)
            assert d["counter"] == seq % MOD[mode]
            joints = [ident - 0x180] if mode == "classic" else range(1, n + 1)
            for j in joints:
                key = "" if mode == "classic" else str(j)
                assert abs(d["q_p" + key] - q_p[j - 1]) <= a / 2
                assert abs(d["phi_p" + key] - phi_p[j - 1]) <= a / 2
                assert abs(d["phi_c" + key] - phi_c[j - 1]) <= v / 2


def position_signal(message, name):
    """(quantity, joint) of a position signal: phi_c2 -> ("phi_c", 2); STATE_J3's q_p -> ("q_p", 3)."""
    m = re.fullmatch(r"(q_p|phi_p|phi_c)(\d*)", name)
    return (m[1], int(m[2]) if m[2] else message.frame_id - 0x180) if m else None


@pytest.mark.parametrize("mode,n,dbc", CASES)
def test_cantools_frames_decode_with_the_codec(mode, n, dbc):
    db = cantools.database.load_file(dbc)
    rng = random.Random(2000 + n)
    a, v = LSB[mode]
    cyclic = [m for m in db.messages if m.frame_id == 0x080 or 0x180 < m.frame_id < 0x210]
    for trial in range(8):
        phi_p, phi_c, q_p = values(rng, mode, n)
        truth = {"q_p": q_p, "phi_p": phi_p, "phi_c": phi_c}
        counter = rng.randrange(MOD[mode])
        sent = []
        for m in cyclic:
            fields = {"crc": 0, "counter": counter}
            for s in m.signals[2:]:
                kind, j = position_signal(m, s.name)
                fields[s.name] = truth[kind][j - 1] if j <= n else 0.0
            data = protect(m.frame_id, db.encode_message(m.frame_id, fields), m.is_fd)
            sent.append((m, text(m.frame_id, data, m.is_fd), db.decode_message(m.frame_id, data)))
        out = codec("decode", "--mode", mode, "--n", n, *[t for _, t, _ in sent], ok=False)
        lines = out.stdout.splitlines()
        assert len(lines) == len(sent)
        for (m, t, theirs), line in zip(sent, lines):
            mine = parse(line)
            joints = {position_signal(m, s)[1] for s in theirs if position_signal(m, s)}
            if min(joints) > n:  # a block or joint this arm does not have
                assert mine == {"error": "id"}, t
                continue
            assert int(mine["counter"]) == counter, t
            for name, value in theirs.items():
                if name in ("crc", "counter"):
                    continue
                kind, j = position_signal(m, name)
                if j > n:
                    assert f"{kind}{j}" not in mine
                    continue
                assert float(mine[f"{kind}{j}"]) == value, (t, name)
                assert abs(value - truth[kind][j - 1]) <= (v if kind == "phi_c" else a) / 2


def test_heartbeat_and_emergency_both_ways():
    db = cantools.database.load_file(CLASSIC)
    hb = frames(codec("encode", "heartbeat", "--node", 127, "--nmt", 5, "--state", 2,
                      "--reason", 1, "--counter", 9).stdout)[0]
    assert hb[0] == 0x77F and crc_ok(*hb)
    assert db.decode_message(hb[0], hb[1], decode_choices=False) == {
        "crc": hb[1][0], "counter": 9, "state": 2, "nmt": 5, "reason": 1}
    assert str(db.decode_message(hb[0], hb[1])["state"]) == "HOLD"
    em = frames(codec("encode", "emcy", "--node", 2, "--joint", 2, "--code", 0x2310, "--reg", 2,
                      "--info", 77, "--counter", 3).stdout)[0]
    assert em[0] == 0x082 and crc_ok(*em)
    d = db.decode_message(em[0], em[1])
    assert (str(d["code"]), d["joint"], d["reg"], d["info"]) == ("motor over-current", 2, 2, 77)
    data = protect(0x703, db.encode_message(0x703, {"crc": 0, "counter": 4, "state": 3, "nmt": 4,
                                                    "reason": 0}), False)
    assert parse(codec("decode", "--n", 3, text(0x703, data, False)).stdout) == {
        "kind": "heartbeat", "node": "3", "counter": "4", "part": "0", "nmt": "4", "state": "3",
        "reason": "0"}


def test_codec_refuses_what_it_cannot_carry():
    phi = lambda *v: ",".join(map(str, v))
    for bad, why in [(("nan", 0, 0, 0.1, 0.1, 0.1), "nonfinite"), ((8.0, 0, 0, 0.1, 0.1, 0.1), "range"),
                     ((0, 0, 0, -0.001, 0.1, 0.1), "range"), ((0, 0, 0, 0.1, 2.0, 0.1), "range"),
                     ((0, "inf", 0, 0.1, 0.1, 0.1), "nonfinite")]:
        p = codec("encode", "cmd", "--n", 3, "--tick", 1, "--phi", phi(*bad), ok=False)
        assert p.returncode == 1 and p.stdout == f"error={why}\n"
    good = codec("encode", "cmd", "--n", 3, "--tick", 1, "--phi", phi(0, 0, 0, 0.1, 0.1, 0.1)).stdout.split()
    flipped = good[0][:-1] + ("0" if good[0][-1] != "0" else "1")
    p = codec("decode", "--n", 3, flipped, good[0][:-2], "123#00", good[1], ok=False)
    assert p.returncode == 1
    assert [parse(l).get("error") for l in p.stdout.splitlines()] == ["crc", "dlc", "id", None]


KEY = bytes(range(0x40, 0x60))  # a fixed 32-byte key
OTHER_KEY = bytes(range(0x41, 0x61))


def mac(key, ident, data, fv):
    """The first 8 bytes of HMAC-SHA256 over [id, len, fv, bytes 2..len-13], docs/can.md."""
    msg = bytes([ident & 0xFF, ident >> 8, len(data)]) + fv.to_bytes(8, "little") + data[2:-12]
    return hmac.new(key, msg, hashlib.sha256).digest()[:8]


@pytest.mark.parametrize("n", [3, 5])
def test_authenticated_frames_decode_with_cantools_and_their_mac_verifies(n):
    db = cantools.database.load_file(fd_dbc(n, True))
    rng = random.Random(3000 + n)
    a, v = LSB["fd"]
    for trial in range(6):
        phi_p, phi_c, q_p = values(rng, "fd", n)
        tick = rng.randrange(0, 1 << 20)
        fv = 1700000000000000 + rng.randrange(0, 1 << 40)
        key = ["--mode", "fd", "--n", n, "--key-hex", KEY.hex(), "--fv", fv]
        cmd = frames(codec("encode", "cmd", *key, "--tick", tick,
                           "--phi", ",".join(map(repr, phi_p + phi_c))).stdout)
        state = frames(codec("encode", "state", *key, "--seq", tick, "--q-p", ",".join(map(repr, q_p)),
                             "--phi-p", ",".join(map(repr, phi_p)),
                             "--phi-c", ",".join(map(repr, phi_c))).stdout)
        assert len(cmd) == len(state) == 1
        for ident, data, fd in cmd + state:
            assert fd and crc_ok(ident, data, fd)
            assert len(data) == db.get_message_by_frame_id(ident).length
            d = db.decode_message(ident, data)
            assert d["counter"] == tick % 256
            assert d["FRESHNESS"] == fv & 0xFFFFFFFF
            assert int(d["MAC"]).to_bytes(8, "little") == mac(KEY, ident, data, fv)
            assert mac(OTHER_KEY, ident, data, fv) != data[-8:]
            assert mac(KEY, ident, data, fv + 1) != data[-8:]
            for j in range(n):
                assert abs(d[f"phi_p{j + 1}"] - phi_p[j]) <= a / 2
                assert abs(d[f"phi_c{j + 1}"] - phi_c[j]) <= v / 2
            # the codec verifies against the last accepted value, refuses a replay and another key
            t = text(ident, data, fd)
            got = parse(codec("decode", *key[:5], KEY.hex(), "--fv-last", fv - 1, t).stdout)
            assert int(got["fv"]) == fv and int(got["fv_low"]) == fv & 0xFFFFFFFF
            assert got["mac"] == data[-8:].hex().upper()
            replay = codec("decode", *key[:5], KEY.hex(), "--fv-last", fv, t, ok=False)
            assert replay.returncode == 1 and replay.stdout == "error=freshness\n"
            forged = codec("decode", *key[:5], OTHER_KEY.hex(), "--fv-last", fv - 1, t, ok=False)
            assert forged.returncode == 1 and forged.stdout == "error=mac\n"


def test_authenticated_frames_made_by_cantools_verify_in_the_codec():
    db = cantools.database.load_file(fd_dbc(3, True))
    m = db.get_message_by_frame_id(0x181)
    fv = (5 << 32) + 1234
    fields = {s.name: 0 for s in m.signals}
    fields.update({"counter": 7, "q_p1": 0.5, "phi_p1": 0.5, "phi_c1": 0.25, "FRESHNESS": fv & 0xFFFFFFFF})
    data = bytearray(db.encode_message(0x181, fields))
    data[-8:] = mac(KEY, 0x181, bytes(data), fv)
    data = protect(0x181, bytes(data), True)
    got = parse(codec("decode", "--mode", "fd", "--n", 3, "--key-hex", KEY.hex(), "--fv-last",
                      (5 << 32) - 1000, text(0x181, data, True)).stdout)
    assert int(got["fv"]) == fv and float(got["q_p1"]) == 0.5 and got["counter"] == "7"
    # without a key the layout decodes, unverified; classic CAN and more than 6 joints cannot
    plain = parse(codec("decode", "--mode", "fd", "--n", 3, "--auth", 1, text(0x181, data, True)).stdout)
    assert "fv" not in plain and int(plain["fv_low"]) == 1234
    for bad in (["--mode", "classic", "--n", 3], ["--mode", "fd", "--n", 7]):
        p = codec("encode", "cmd", *bad, "--key-hex", KEY.hex(), "--fv", 1, "--tick", 1, "--phi",
                  ",".join(["0.1"] * (2 * int(bad[-1]))), ok=False)
        assert p.returncode == 1 and p.stdout == "error=arg\n"


def test_load_table_in_the_docs_is_the_load_model():
    rows = re.findall(r"^\| (\d)R \| (classic|FD|FD \+ MAC) \| (\d+) Hz \| ([\d.]+ Mbit/s|-) \| (\d+) \+ (\d+) \| "
                      r"([\d.]+) \| ([\d.]+) \| ([\d.]+) % \|", (ROOT / "docs" / "can.md").read_text(),
                      re.M)
    assert len(rows) >= 6
    assert any(mode == "FD + MAC" for _, mode, *rest in rows)
    for n, mode, rate, data, cmd, state, per_ms, bits, load in rows:
        args = ["load", "--n", n, "--rate", rate, "--mode", "classic" if mode == "classic" else "fd"]
        if mode == "FD + MAC":
            args += ["--auth", 1]
        if data != "-":
            args += ["--data-rate", float(data.split()[0]) * 1e6]
        got = parse(codec(*args).stdout)
        assert (got["cmd_frames"], got["state_frames"]) == (cmd, state)
        assert f"{float(got['frames_per_ms']):.2f}" == per_ms, (n, mode, rate)
        assert f"{float(got['bits_per_ms']):.1f}" == bits, (n, mode, rate)
        assert f"{100 * float(got['load']):.1f}" == load, (n, mode, rate)
