"""tools/lcmlog.py (lcm.EventLog and the generated Python types) against what the C side writes:
the fingerprints of the C code, a plan file of pcc-plan (decoded, checked against pcc-rt --check
and the summary, re-encoded byte for byte, played by pcc-rt --plan-samples), clean one-line
errors on corrupt files, and a fixed-seed fuzz."""
import os
import random
import re
import subprocess
import sys
import zlib
from pathlib import Path

import lcm
import pytest

ROOT = Path(__file__).resolve().parents[1]
BUILD = Path(os.environ.get("PCC_BUILD_DIR", ROOT / "build"))
sys.path.insert(0, str(ROOT / "tools"))
import lcmlog  # noqa: E402

ARM = ROOT / "arms" / "anthropomorphic_3r.yaml"


@pytest.fixture
def types(lcm_types):
    return lcm_types


@pytest.fixture
def plan(block_plan):
    return block_plan


def generated_hashes(gen_dir):
    """{type name: base hash} from lcm-gen's C output."""
    out = {}
    for f in Path(gen_dir).glob("*.c"):
        text = f.read_text()
        m = re.search(r"hash = \(uint64_t\)0x([0-9a-f]+)LL", text)
        name = re.search(r"int64_t __(\w+)_get_hash\(void\)", text)
        if m and name:
            out[name.group(1)] = int(m.group(1), 16)
    return out


def rotated(h):
    """A message's fingerprint from its hash: rotated left by one (no nested types)."""
    return ((h << 1) | (h >> 63)) & ((1 << 64) - 1)


def test_fingerprints_are_lcm_gens(types):
    """The Python types and the C code the runtime links agree on every fingerprint, for each
    type of lcm_types/ (a build directory may still hold the C code of a type since removed)."""
    gen = generated_hashes(BUILD / "lcm_types" / "gen")
    py = lcmlog.message_types(types)
    declared = {"pcc_" + p.stem for p in (ROOT / "lcm_types").glob("*.lcm")}
    assert {lcmlog.type_name(c).replace(".", "_") for c in py.values()} == declared
    assert len(declared) == 9 and declared <= set(gen)
    for fp, cls in py.items():
        assert rotated(gen[lcmlog.type_name(cls).replace(".", "_")]) == fp, cls


def test_fingerprint_of_other_declarations(tmp_path):
    """Variable and multi-dimensional arrays, strings, booleans, no package: the Python type's
    hash as the C code's, and lcmlog.decode exact on its messages."""
    text = """
    // a comment
    struct misc_t {
        const double SCALE = 1.5e-3, OFFSET = -2;
        int16_t n; int8_t m;
        double rows[n][3];
        string names[m];
        boolean ok; byte raw[n];
        float f /* inline */ ;
    }
    """
    (tmp_path / "misc_t.lcm").write_text(text)
    subprocess.run(["lcm-gen", "-c", "--c-cpath", str(tmp_path), "--c-hpath", str(tmp_path), "-p", "--ppath",
                    str(tmp_path), str(tmp_path / "misc_t.lcm")], check=True, capture_output=True, timeout=60)
    sys.path.insert(0, str(tmp_path))
    try:
        from misc_t import misc_t as t
    finally:
        sys.path.remove(str(tmp_path))
    assert rotated(generated_hashes(tmp_path)["misc_t"]) == lcmlog.fingerprint(t)
    assert {k: getattr(t, k) for k in ("SCALE", "OFFSET")} == {"SCALE": 1.5e-3, "OFFSET": -2.0}
    msg = {"n": 2, "m": 2, "rows": [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], "names": ["a", "bc"], "ok": True,
           "raw": b"\x01\xff", "f": 0.5}
    m = t()
    for k, v in msg.items():
        setattr(m, k, v)
    data = m.encode()
    got = lcmlog.fields(lcmlog.decode(t, data))
    got["rows"] = [list(r) for r in got["rows"]]  # rows decode as tuples
    assert got == msg
    assert one_line_error(lcmlog.decode, t, data[:-2]) == f"misc_t: truncated, {len(data) - 2} bytes"
    assert one_line_error(lcmlog.decode, t, data + b"\0") == "misc_t: 1 bytes after the message"


CHECK_LINE = (r"pcc-rt: plan .* ok: (\d+) knots, (periodic, )?(\d+) passes of (\S+) s, ramps (\S+) s, "
              r"(\d+) ticks at (\d+) us, arm '([^']+)'\n")


def test_plan_header_matches_runtime_and_summary(plan, types):
    path, summary = plan
    header, knots = lcmlog.read_plan(path, types)
    p = subprocess.run([str(BUILD / "bin" / "pcc-rt"), "--plan", str(path), "--arm", str(ARM), "--check"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    m = re.fullmatch(CHECK_LINE, p.stdout)
    assert m, p.stdout
    s = summary["plan"]
    assert header.knot_count == int(m[1]) == len(knots) == s["knots"] == 104
    assert path.stat().st_size == s["bytes"] == 35877
    assert (header.periodic, m[2], s["periodic"]) == (0, None, False)
    assert header.turns == int(m[3]) == s["turns"] == 1 and header.s_end == 1.0
    assert (header.pass_s, header.ramp_s, header.duration_s) == (float(m[4]), float(m[5]), s["duration_s"]) \
        == (10.0, 0.0, 10.0)
    assert int(m[6]) == s["checked_ticks"] == 10001
    assert header.dt_us == int(m[7]) == s["dt_us"] == 1000
    assert lcmlog.c_string(header.arm_name) == m[8] == "anthropomorphic-3r"
    assert header.knots_crc32 & 0xFFFFFFFF == s["knots_crc32"]
    assert header.n_q == len(summary["q0"]) == 6
    assert (header.n_joints, header.m_p, header.m_x) == (3, 2, 5)
    assert (header.interp_position, header.interp_compliance, header.interp_joint) == tuple(
        s["interpolation"][k] for k in ("position", "compliance", "joint"))
    # the first knot is the summary's start, and the plan's x the task's start (0.3, 0.15)
    q, _, _, x, _, _ = lcmlog.knot_values(header, knots[0])
    assert q == pytest.approx(summary["q0"], abs=1e-12)
    assert x[:2] == pytest.approx([0.3, 0.15], abs=1e-9)
    assert knots[0].s == 0.0 and knots[-1].s == 1.0


def test_plan_samples_are_the_runtimes_ticks(plan, types):
    """plan_samples: one row a tick of the 10 s plan, from its first knot to the task's end."""
    path, summary = plan
    header, knots = lcmlog.read_plan(path, types)
    samples = lcmlog.plan_samples(path, ARM, BUILD)
    assert len(samples) == summary["plan"]["checked_ticks"] == 10001
    assert [r.tick for r in samples[:3]] == [0, 1, 2] and samples[-1].tick == 10000
    assert (samples[0].tau, samples[0].t, samples[-1].tau, samples[-1].t, samples[-1].s) == (0.0, 0.0, 10.0, 1.0, 1.0)
    assert {len(r.q) for r in samples} == {6} and {len(r.x) for r in samples} == {5}
    assert {len(r.phi) for r in samples} == {6}
    q0, _, _, x0, _, _ = lcmlog.knot_values(header, knots[0])
    assert samples[0].q == tuple(q0) and samples[0].x == tuple(x0)
    assert samples[-1].x[:2] == pytest.approx([0.7, 0.15], abs=1e-12)
    # without a ramp the plan runs at full speed from its first tick: x_dot = x'(s) / D
    _, _, _, _, dx0, _ = lcmlog.knot_values(header, knots[0])
    assert samples[0].x_dot == pytest.approx([v / 10.0 for v in dx0], abs=1e-15)


def test_plan_samples_pass_on_the_runtimes_refusal(plan, types, tmp_path):
    """pcc-rt's one line, as it printed it: a plan for another arm, a damaged knot read without
    read_plan's checks (the header given), a missing pcc-rt."""
    path = plan[0]
    header, _ = lcmlog.read_plan(path, types)
    other = ROOT / "arms" / "anthropomorphic_3r_horizontal.yaml"
    msg = one_line_error(lcmlog.plan_samples, path, other, BUILD)
    assert msg.startswith(f"pcc-rt: {path}: plan: made for arm 'anthropomorphic-3r' (crc "), msg
    assert msg.endswith(": gravity: plan on, arm file off"), msg
    bad = tmp_path / "bad.lcm"
    ev = lcmlog.read_log(path)
    data = bytearray(ev[6].data)
    data[40] ^= 0x10
    ev[6].data = bytes(data)
    lcmlog.write_log(bad, ev)
    assert one_line_error(lcmlog.plan_samples, bad, ARM, BUILD, None, header) == (
        f"pcc-rt: {bad}: plan: knot 5: its CRC does not match (damaged)")
    assert one_line_error(lcmlog.plan_samples, path, ARM, BUILD, 2) == (
        f"pcc-rt: --turns: {path} holds a plan that is not periodic (it plays its 1 passes)")
    assert one_line_error(lcmlog.plan_samples, path, ARM, tmp_path, None, header) == (
        f"{tmp_path / 'bin' / 'pcc-rt'}: not built (build the project first: make)")


def test_fingerprints_of_the_plan(plan, types):
    events = lcmlog.read_log(plan[0])
    fp = {"PCC_PLAN_HEADER": lcmlog.fingerprint(types.plan_header_t),
          "PCC_PLAN_KNOT": lcmlog.fingerprint(types.plan_knot_t)}
    assert {int.from_bytes(e.data[:8], "big") == fp[e.channel] for e in events} == {True}


def test_reencoded_plan_is_byte_identical(plan, types, tmp_path):
    path = plan[0]
    events = lcmlog.read_log(path)
    by_fp = lcmlog.message_types(types)
    again = [lcm.Event(e.eventnum, e.timestamp, e.channel, lcmlog.decode_any(e.data, by_fp)[1].encode())
             for e in events]
    out = tmp_path / "again.lcm"
    lcmlog.write_log(out, again)
    assert out.read_bytes() == path.read_bytes()


def signed(crc):
    """A CRC-32 as the int32_t field that holds its bit pattern."""
    return crc - (1 << 32) if crc >= 1 << 31 else crc


def sealed(knot):
    """The knot encoded with its own CRC made to match (the CRC covers all bytes before it)."""
    knot.crc32 = 0
    data = knot.encode()
    knot.crc32 = signed(zlib.crc32(data[:-4]))
    return knot.encode()


def reheaded(types, events, **edit):
    """The events with the header's knot CRC (and any field in edit) made to match the knots."""
    h = lcmlog.decode(types.plan_header_t, events[0].data)
    for k, v in edit.items():
        setattr(h, k, v)
    crc = 0
    for e in events[1:]:
        crc = zlib.crc32(e.data, crc)
    h.knots_crc32 = signed(crc)
    events[0].data = h.encode()
    return events


def small_plan(plan, types, tmp_path, n=30):
    """The plan's first n knots as a plan of its own for read_plan's checks: count, s_end and
    CRC rewritten."""
    events = lcmlog.read_log(plan[0])[:n + 1]
    last = lcmlog.decode(types.plan_knot_t, events[-1].data)
    out = tmp_path / "small.lcm"
    lcmlog.write_log(out, reheaded(types, events, knot_count=n, s_end=last.s))
    return out


def one_line_error(fn, *args):
    with pytest.raises(lcmlog.LcmLogError) as e:
        fn(*args)
    msg = str(e.value)
    assert msg and "\n" not in msg
    return msg


def test_corrupt_files_give_one_clear_line(plan, types, tmp_path):
    good = small_plan(plan, types, tmp_path)
    header, knots = lcmlog.read_plan(good, types)
    assert header.knot_count == len(knots) == 30
    raw = good.read_bytes()
    bad = tmp_path / "bad.lcm"
    second = lcmlog.read_log(good)[1].offset
    bad_sync = tmp_path / "bad_sync.lcm"
    bad_sync.write_bytes(raw[:second] + b"\x00" + raw[second + 1:])
    assert one_line_error(lcmlog.read_plan, bad_sync, types) == (
        f"{bad_sync}: event 1 at byte {second}: sync word 0x00a1da01, expected 0xeda1da01")
    last = lcmlog.read_log(good)[-1].offset
    bad.write_bytes(raw[:-10])  # a knot is 294 bytes (33 values), its channel name 13
    assert one_line_error(lcmlog.read_plan, bad, types) == (
        f"{bad}: event 30 at byte {last}: truncated, 308 bytes of channel and data, 298 left")
    bad.write_bytes(raw[:last + 5])
    assert one_line_error(lcmlog.read_plan, bad, types) == (
        f"{bad}: event 30 at byte {last}: truncated, 5 of 28 header bytes")
    # a whole event short: the count says so
    lcmlog.write_log(bad, lcmlog.read_log(good)[:-1])
    assert one_line_error(lcmlog.read_plan, bad, types) == f"{bad}: 29 knots, the header says 30"
    # a knot missing in the middle: the gap says so, before the count
    ev = lcmlog.read_log(good)
    lcmlog.write_log(bad, reheaded(types, ev[:6] + ev[7:], knot_count=29))
    assert one_line_error(lcmlog.read_plan, bad, types) == f"{bad}: gap: knot 6 where 5 was due"
    # a flipped byte in a knot: its own CRC says so, whichever field it hit
    for at in (12, 20, 40, -2):  # index, s, v[1], its CRC
        ev = lcmlog.read_log(good)
        data = bytearray(ev[6].data)
        data[at] ^= 0x04
        ev[6].data = bytes(data)
        lcmlog.write_log(bad, ev)
        assert one_line_error(lcmlog.read_plan, bad, types) == f"{bad}: knot 5: its CRC does not match (damaged)"
    # a knot changed and sealed again: the CRC over the knots says so
    ev = lcmlog.read_log(good)
    k = lcmlog.decode(types.plan_knot_t, ev[6].data)
    k.v = list(k.v)
    k.v[0] += 1e-9
    ev[6].data = sealed(k)
    lcmlog.write_log(bad, ev)
    assert re.fullmatch(rf"{re.escape(str(bad))}: CRC of the knots is [0-9a-f]{{8}}, the header says [0-9a-f]{{8}}",
                        one_line_error(lcmlog.read_plan, bad, types))
    # s out of order, sealed, with a matching header: the order says so
    ev = lcmlog.read_log(good)
    k = lcmlog.decode(types.plan_knot_t, ev[6].data)
    k.s = lcmlog.decode(types.plan_knot_t, ev[5].data).s
    ev[6].data = sealed(k)
    lcmlog.write_log(bad, reheaded(types, ev))
    assert one_line_error(lcmlog.read_plan, bad, types) == (
        f"{bad}: knot 5 at s = {k.s!r}: expected 0 first, increasing, {header.s_end!r} last")
    # the last knot short of s_end
    lcmlog.write_log(bad, reheaded(types, lcmlog.read_log(good), s_end=header.s_end * 2))
    assert one_line_error(lcmlog.read_plan, bad, types) == (
        f"{bad}: knot 29 at s = {header.s_end!r}: expected 0 first, increasing, {header.s_end * 2!r} last")
    # a knot of another size than the header's dimensions
    ev = lcmlog.read_log(good)
    k = lcmlog.decode(types.plan_knot_t, ev[3].data)
    k.v, k.n_v = list(k.v) + [0.0], k.n_v + 1
    ev[3].data = sealed(k)
    lcmlog.write_log(bad, reheaded(types, ev))
    assert one_line_error(lcmlog.read_plan, bad, types) == f"{bad}: knot 2: 34 values, expected 33 (3 (n_q + m_x))"
    # a message of another type where a knot belongs
    ev = lcmlog.read_log(good)
    ev[3].data = types.joint_state_t().encode()
    lcmlog.write_log(bad, ev)
    assert one_line_error(lcmlog.read_plan, bad, types) == (
        f"{bad}: knot 2: pcc.plan_knot_t: fingerprint {lcmlog.fingerprint(types.joint_state_t):#018x}, "
        f"expected {lcmlog.fingerprint(types.plan_knot_t):#018x}")
    # another channel, another version, a file that is not there
    ev = lcmlog.read_log(good)
    ev[3].channel = "PCC_PLAN_SAMPLE"
    lcmlog.write_log(bad, ev)
    assert one_line_error(lcmlog.read_plan, bad, types) == f"{bad}: event 3 on PCC_PLAN_SAMPLE, expected PCC_PLAN_KNOT"
    lcmlog.write_log(bad, reheaded(types, lcmlog.read_log(good), format_version=1))
    assert one_line_error(lcmlog.read_plan, bad, types) == f"{bad}: format version 1, expected {types.plan_header_t.FORMAT_VERSION}"
    assert one_line_error(lcmlog.read_log, tmp_path / "missing.lcm") == (
        f"{tmp_path / 'missing.lcm'}: cannot read (No such file or directory)")
    # the command line: one line on stderr, exit 2
    p = subprocess.run([sys.executable, str(ROOT / "tools" / "lcmlog.py"), str(bad_sync), "--summary"],
                       capture_output=True, text=True, timeout=60)
    assert (p.returncode, p.stdout) == (2, "")
    assert p.stderr == f"lcmlog: {bad_sync}: event 1 at byte {second}: sync word 0x00a1da01, expected 0xeda1da01\n"


def test_summary_command_line(plan):
    p = subprocess.run([sys.executable, str(ROOT / "tools" / "lcmlog.py"), str(plan[0]), "--summary"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout == "PCC_PLAN_HEADER pcc.plan_header_t 1\nPCC_PLAN_KNOT pcc.plan_knot_t 104\n"


def test_fuzzed_plans_fail_cleanly_or_decode(plan, types, tmp_path):
    """Byte flips anywhere (seed 1): either the plan still reads (a flip in an event number or a
    timestamp) or one clean error; never another exception."""
    raw = bytearray(small_plan(plan, types, tmp_path).read_bytes())
    by_fp = lcmlog.message_types(types)
    rng = random.Random(1)
    f = tmp_path / "fuzz.lcm"
    outcomes = {"ok": 0, "error": 0}
    for _ in range(300):
        buf = bytearray(raw)
        for _ in range(rng.randint(1, 4)):
            buf[rng.randrange(len(buf))] ^= 1 << rng.randrange(8)
        f.write_bytes(bytes(buf))
        try:
            lcmlog.read_plan(f, types)
            outcomes["ok"] += 1
        except lcmlog.LcmLogError as e:
            assert str(e) and "\n" not in str(e)
            outcomes["error"] += 1
        # decoding every event by its fingerprint alone, without the plan's checks
        try:
            for ev in lcmlog.read_log(f):
                lcmlog.decode_any(ev.data, by_fp)
        except lcmlog.LcmLogError as e:
            assert str(e) and "\n" not in str(e)
    assert outcomes["error"] > 250 and outcomes["ok"] > 0, outcomes

