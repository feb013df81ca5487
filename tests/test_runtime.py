"""pcc-rt on plans made here by pcc-plan: a good plan plays, every corrupted one is refused with
one line on stderr and exit status 2."""
import json
import math
import os
import re
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BUILD = Path(os.environ.get("PCC_BUILD_DIR", ROOT / "build"))
sys.path.insert(0, str(ROOT / "tools"))
import lcmlog  # noqa: E402

PLAN = BUILD / "bin" / "pcc-plan"
RT = BUILD / "bin" / "pcc-rt"
ARM = ROOT / "arms" / "anthropomorphic_3r.yaml"
SYNC = 0xEDA1DA01


def shortened(task, tmp, seconds):
    text = (ROOT / "tasks" / task).read_text()
    assert "execution: {duration_s: 10, rate_hz: 1000}" in text, task
    text = text.replace("execution: {duration_s: 10, rate_hz: 1000}",
                        "execution: {duration_s: %g, rate_hz: 1000}" % seconds)
    path = tmp / task
    path.write_text(text)
    return path


def make_plan(task, tmp, seconds=0.3):
    out = tmp / (task + ".lcm")
    subprocess.run([PLAN, "instantaneous", shortened(task, tmp, seconds), "--out", out],
                   check=True, capture_output=True)
    return out


def read_events(path):
    """LCM log events as [channel, data] (big-endian framing)."""
    raw = path.read_bytes()
    events, pos = [], 0
    while pos < len(raw):
        sync, _, _, clen, dlen = struct.unpack_from(">IqqII", raw, pos)
        assert sync == SYNC
        pos += 28
        ch = raw[pos:pos + clen].decode()
        pos += clen
        events.append([ch, bytearray(raw[pos:pos + dlen])])
        pos += dlen
    return events


def write_events(path, events):
    out = bytearray()
    for i, (ch, data) in enumerate(events):
        out += struct.pack(">IqqII", SYNC, i, 0, len(ch), len(data)) + ch.encode() + data
    path.write_bytes(bytes(out))


def fix_crc(events):
    """Rewrites the header's knots_crc32 (its last 4 bytes) to match the knots."""
    crc = 0
    for _, data in events[1:]:
        crc = zlib.crc32(data, crc)
    events[0][1][-4:] = struct.pack(">I", crc)


def seal(data):
    """Rewrites a knot's own crc32 (its last 4 bytes) to match the bytes before it."""
    data[-4:] = struct.pack(">I", zlib.crc32(bytes(data[:-4])))


def run_rt(plan, *extra, arm=ARM):
    return subprocess.run([RT, "--plan", plan, "--arm", arm, *extra], capture_output=True, text=True)


def refused(res, word):
    assert res.returncode == 2, res
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert word in lines[0], lines[0]
    assert res.stdout == ""


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    return make_plan("block_3r.yaml", tmp_path_factory.mktemp("plan"))


def test_good_plan_checks_and_plays(plan):
    res = run_rt(plan, "--check")
    assert res.returncode == 0, res.stderr
    res = run_rt(plan, "--loopback", "--ticks", "200")
    assert res.returncode == 0, res.stderr
    stats = dict(zip(res.stdout.split()[1::2], res.stdout.split()[2::2]))
    assert stats["state"] == "RUN" and stats["ticks"] == "200", res.stdout
    assert float(stats["task_error"]) < 1e-9


# an encoded knot: fingerprint (8), index (8), s (8), n_v (2), v (8 n_v), crc32 (4)
V0 = 26


def test_corrupted_crc(plan, tmp_path):
    ev = read_events(plan)
    ev[40][1][V0 + 7] ^= 0x01  # least significant byte of v[0] (big-endian double)
    bad = tmp_path / "crc.lcm"
    write_events(bad, ev)
    refused(run_rt(bad, "--check"), "knot 39: its CRC does not match")


def test_corrupted_crc_over_the_knots(plan, tmp_path):
    ev = read_events(plan)
    ev[40][1][V0 + 7] ^= 0x01
    seal(ev[40][1])  # the knot's own CRC matches, the header's over all knots does not
    bad = tmp_path / "crc.lcm"
    write_events(bad, ev)
    refused(run_rt(bad, "--check"), "CRC of the knots")


def test_truncated(plan, tmp_path):
    raw = plan.read_bytes()
    bad = tmp_path / "truncated.lcm"
    bad.write_bytes(raw[: len(raw) // 2])
    refused(run_rt(bad, "--check"), "truncated: ")


def test_gap(plan, tmp_path):
    ev = read_events(plan)
    del ev[20]
    fix_crc(ev)
    bad = tmp_path / "gap.lcm"
    write_events(bad, ev)
    refused(run_rt(bad, "--check"), "gap: knot 20 where 19 was due")


def test_nan_with_a_matching_crc(plan, tmp_path):
    ev = read_events(plan)
    ev[30][1][V0:V0 + 8] = struct.pack(">d", math.nan)  # q[0] of knot 29
    seal(ev[30][1])
    fix_crc(ev)
    bad = tmp_path / "nan.lcm"
    write_events(bad, ev)
    refused(run_rt(bad, "--check"), "knot 29: value is NaN or inf")


def test_wrong_dimensions(tmp_path):
    five = make_plan("planar_5r_particle.yaml", tmp_path, 0.05)
    refused(run_rt(five, "--check"), "dimensions")


def test_wrong_arm(plan, tmp_path):
    text = ARM.read_text()
    arm = tmp_path / "arm.yaml"
    for old, new in (("{length: 0.43,", "{length: 0.431,"), ("name: anthropomorphic-3r ", "name: other-3r ")):
        assert text.count(old) == 1, old
        arm.write_text(text.replace(old, new))
        refused(run_rt(plan, "--check", arm=arm), "arm")


def test_rate_mismatch(plan):
    refused(run_rt(plan, "--check", "--rate", "500"), "checked for a 1000 us tick, the runtime ticks every 2000 us")


def test_bad_arm_config_and_arguments(plan, tmp_path):
    arm = tmp_path / "arm.yaml"
    arm.write_text("arm: {name: x, links: [{length: 0.5, mass: 1}]}\n")
    refused(run_rt(plan, arm=arm), "arm.links[0]: unknown key 'mass'")
    refused(run_rt(plan, "--rate", "fast"), "--rate")
    refused(run_rt(plan, "--bogus"), "unknown argument")
    res = subprocess.run([RT, "--help"], capture_output=True, text=True)
    assert res.returncode == 0 and "--plan" in res.stdout


def test_lcm_memq_without_a_plant_stays_in_init(plan):
    res = run_rt(plan, "--lcm-url", "memq://", "--ticks", "50")
    assert res.returncode == 0, res.stderr
    assert " state INIT " in res.stdout and " ticks 50 " in res.stdout, res.stdout


def test_tick_budgets(plan, tmp_path):
    """Budgets that hold on a shared 2-core machine: instructions per tick by callgrind (34,000
    measured for the 3R-VSA tick with the dynamic feedforward; budget 60,000), compute time per
    tick over 2000 ticks (p99 <= 100 us; measured ~20 us); deadline misses are counted and
    printed, not assumed zero (a shared machine misses some)."""
    res = run_rt(plan, "--loopback", "--ticks", "2000")
    assert res.returncode == 0, res.stderr
    m = re.search(r"compute_us mean ([0-9.]+) p99 ([0-9]+) max ([0-9]+)", res.stdout)
    assert m, res.stdout
    mean, p99 = float(m.group(1)), int(m.group(2))
    misses = int(re.search(r"deadline_misses ([0-9]+)", res.stdout).group(1))
    print("compute per tick: mean %.1f us, p99 %d us, max %s us; deadline misses %d of 2000"
          % (mean, p99, m.group(3), misses))
    assert mean < 50.0, res.stdout
    assert p99 <= 100, res.stdout
    out = tmp_path / "cg.out"
    cg = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=%s" % out,
                         "--toggle-collect=pcc_tick_process", BUILD / "bin" / "rt_noheap_test",
                         ARM, plan], capture_output=True, text=True)
    assert cg.returncode == 0, cg.stderr
    ticks = int(cg.stdout.split()[0])
    collected = int(cg.stderr.split("Collected :")[1].split()[0])
    per_tick = collected / ticks
    print("instructions per tick: %.0f" % per_tick)
    assert per_tick < 60000


def test_three_crank_turns_from_rest_to_rest(tmp_path):
    """pcc-plan global --turns 3 --ramp 2 on the periodic crank task (4 s a turn): one pass of
    knots, played 3 x 4 + 2 = 14 s, at rest at both ends and back where it started; pcc-rt takes
    it for the horizontal arm and plays the start ramp into full speed."""
    out, summary = tmp_path / "crank.lcm", tmp_path / "crank.json"
    subprocess.run([PLAN, "global", ROOT / "tasks" / "crank_3r_gamma2.yaml", "--turns", "3", "--ramp", "2",
                    "--out", out, "--summary", summary], check=True, capture_output=True)
    plan = json.loads(summary.read_text())["plan"]
    assert (plan["periodic"], plan["duration_s"], plan["turns"], plan["ramp_s"]) == (True, 14.0, 3, 2.0)
    assert plan["bytes"] == out.stat().st_size <= 65536  # a pass of knots, whatever the turns
    events = read_events(out)
    assert len(events) == 1 + plan["knots"]
    # knot: LCM fingerprint, index, s, n_v; one pass: s from 0 to 1
    s = [struct.unpack_from(">qdh", data, 8)[1] for _, data in events[1:]]
    assert s[0] == 0.0 and s[-1] == 1.0 and all(a < b for a, b in zip(s, s[1:]))
    arm = ROOT / "arms" / "anthropomorphic_3r_horizontal.yaml"
    res = run_rt(out, "--check", arm=arm)
    assert res.returncode == 0, res.stderr
    assert f"ok: {plan['knots']} knots, periodic, 3 passes of 4 s, ramps 2 s, 14001 ticks at 1000 us" in res.stdout
    samples = lcmlog.plan_samples(out, arm, BUILD)
    assert len(samples) == 14001
    t = [r.t for r in samples]
    assert t[0] == 0.0 and t[-1] == 1.0 and min(t) >= 0.0 and max(t) <= 1.0
    assert (samples[0].s, samples[-1].s) == (0.0, 3.0)
    first, last = samples[0], samples[-1]
    assert max(map(abs, first.q_dot + last.q_dot + first.x_dot + last.x_dot)) == 0.0
    assert max(abs(a - b) for a, b in zip(first.q, last.q)) < 1e-9
    # at full speed every pass plays the same knots: t = 0.25 of the second and third pass
    a, b = samples[6000], samples[10000]
    assert (a.t, b.t) == (0.25, 0.25)
    assert max(abs(u - v) for u, v in zip(a.q + a.q_dot, b.q + b.q_dot)) < 1e-12
    res = run_rt(out, "--loopback", "--ticks", "2500", arm=arm)
    assert res.returncode == 0, res.stderr
    stats = dict(zip(res.stdout.split()[1::2], res.stdout.split()[2::2]))
    assert stats["state"] == "RUN" and stats["ticks"] == "2500", res.stdout
    assert float(stats["task_error"]) < 1e-9


def test_commands_file_has_every_tick(plan, tmp_path):
    """--commands: one line a tick, tick count and state, then every actuator command exactly
    (hexadecimal floats), the last one the command of the end line's tick."""
    out = tmp_path / "commands.txt"
    res = run_rt(plan, "--loopback", "--ticks", "50", "--feedforward", "static", "--commands", out)
    assert res.returncode == 0, res.stderr
    lines = [l.split() for l in out.read_text().splitlines()]
    assert len(lines) == 50
    assert [int(l[0]) for l in lines] == list(range(2, 52))  # the loopback's first tick runs before
    assert all(len(l) == 2 + 6 and l[1] == "1" for l in lines[20:])  # RUN once the state is fresh
    phi = [float.fromhex(v) for v in lines[-1][2:]]
    assert all(math.isfinite(v) for v in phi)
