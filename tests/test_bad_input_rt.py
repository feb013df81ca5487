"""Bad input to pcc-rt and pcc-sim (docs/reliability.md): damaged plans made here from a pcc-plan
output with fixed seeds (truncated, bit-flipped knots, knots missing, out of order, NaN / inf
or of another size re-encoded with matching CRCs, wrong dimensions), arm files with
inconsistent limits (tests/bad_input/arm/) and bad environment files (tests/bad_input/env/). Each gives one line on stderr and exit status 2 from
the tool that read it, before anything is sent: pcc-rt prints its end line only after its tick
loop, so an empty stdout means no tick ran and no PCC_ACTUATOR_CMD was published (checked on
the wire too, in a network namespace with lcm-logger)."""
import json
import random
import shutil
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

from conftest import BUILD, ROOT, TASKS, run_plan

sys.path.insert(0, str(ROOT / "tools"))
import arm_file  # noqa: E402
import lcmlog  # noqa: E402

RT = BUILD / "bin" / "pcc-rt"
SIM = BUILD / "bin" / "pcc-sim"
ARM = ROOT / "arms" / "anthropomorphic_3r.yaml"
CORPUS = ROOT / "tests" / "bad_input"
ARM_CORPUS = sorted((CORPUS / "arm").glob("*.yaml"))
ENV_CORPUS = sorted((CORPUS / "env").glob("*.yaml"))
PCC = lcmlog.load_types(BUILD)
HEADER_T, KNOT_T = PCC.plan_header_t, PCC.plan_knot_t

# the arm files: what each refusal says, after "pcc-rt: FILE: "
ARM_EXPECT = {
    "actuator_primary_inverted": "runtime.actuator.primary: limits need min < max",
    "actuator_rate_zero": "runtime.actuator.rate: must be > 0, got 0",
    "gain_negative": "runtime.gain: must be >= 0, got -200",
    "joint_limits_inverted": "arm.joint_limits: joint 2 needs min < max",
    "joint_limits_wrong_length": "arm.joint_limits.min: number of entries: expected 3, got 2",
    "joint_rate_negative": "runtime.joint_rate.angle: must be > 0, got -1",
    "link_length_zero": "arm.links[1].length: must be > 0, got 0",
    "vsa_compliance_zero": "arm.vsa.compliance: exponential profile needs min > 0",
    "vsa_phi_inverted": "arm.vsa.phi: limits need min < max",
    "unknown_key": "runtime: unknown key 'feed_forward' (allowed: actuator, coordinates, criterion, dynamics, "
                   "feedforward, gain, input_limits, joint_rate, null_gain)",
    "coordinates_without_redundancy": "runtime.coordinates: general tasks have 9 task coordinates, the arm's 3 "
                                      "joints give 6 joint coordinates: no redundancy (needs at least 5 joints)",
    "joint_limits_beyond_primary": "runtime.actuator.primary: [-6.28319, 6.28319] does not hold joint 1's limits "
                                   "[-7, 7] (arm.joint_limits)",
    "state_rate_below_actuator_rate": "runtime.input_limits.joint_state.rate.actuator: must be >= "
                                      "runtime.actuator.rate 20, got 10: states at the commanded speed would be "
                                      "refused",
    "link_mass_wrong_length": "runtime.dynamics.link_mass: number of entries: expected 3, got 2",
}


def run(*args):
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    """A 0.3 s block plan (104 knots, played in 301 ticks) and its task file."""
    d = tmp_path_factory.mktemp("rt_bad")
    text = (TASKS / "block_3r.yaml").read_text()
    assert "execution: {duration_s: 10, rate_hz: 1000}" in text
    task = d / "block_3r.yaml"
    task.write_text(text.replace("duration_s: 10,", "duration_s: 0.3,"))
    rc, _, err = run_plan("instantaneous", task, "--out", d / "plan.lcm")
    assert rc == 0, err
    return d / "plan.lcm", task


def refused(cmd, fragment=None, prefix=None):
    """Exit 2, exactly one line on stderr (containing fragment), nothing on stdout."""
    rc, out, err = run(*cmd)
    lines = err.strip().splitlines()
    assert rc == 2, (rc, out, err)
    assert len(lines) == 1, err
    if prefix:
        assert lines[0].startswith(prefix), lines[0]
    if fragment:
        assert fragment in lines[0], lines[0]
    assert out == "", "no tick ran, no end line"
    return lines[0]


def refused_by_both(path, task, fragment):
    refused([RT, "--plan", path, "--arm", ARM, "--ticks", 1, "--lcm-url", "memq://"], fragment, "pcc-rt: ")
    refused([SIM, "--task", task, "--start-plan", path, "--timeout", 0.1], fragment, "pcc-sim: ")


def signed(crc):
    """A CRC-32 as the int32_t field that holds its bit pattern."""
    return crc - (1 << 32) if crc >= 1 << 31 else crc


def sealed(knot):
    """The knot encoded with its own CRC made to match."""
    knot.crc32 = 0
    knot.crc32 = signed(zlib.crc32(knot.encode()[:-4]))
    return knot.encode()


def rewrite(src, dst, knot_edit=None, header_edit=None, events=None):
    """The plan (or its events as given) with knot k's fields changed ({field: value}, and
    {"v_entry": (i, value)} for one entry of v), the knot's own CRC and the header's CRC over the knots made to match:
    only the checks of the values can catch it."""
    ev = events if events is not None else lcmlog.read_log(src)
    if knot_edit:
        k, edit = knot_edit
        knot = lcmlog.decode(KNOT_T, ev[k + 1].data)
        for name, v in edit.items():
            if name == "v_entry":
                i, value = v
                name, v = "v", list(knot.v)
                v[i] = value
            setattr(knot, name, v)
        ev[k + 1].data = sealed(knot)
    h = lcmlog.decode(HEADER_T, ev[0].data)
    for name, v in (header_edit or {}).items():
        setattr(h, name, v)
    crc = 0
    for e in ev[1:]:
        crc = zlib.crc32(e.data, crc)
    h.knots_crc32 = signed(crc)
    ev[0].data = h.encode()
    lcmlog.write_log(dst, ev)
    return dst


@pytest.mark.parametrize("seed", range(6))
def test_truncated_plan(tmp_path, plan, seed):
    src, task = plan
    raw = src.read_bytes()
    ev = lcmlog.read_log(src)
    rng = random.Random(seed)
    # at an event boundary (a whole number of knots) or anywhere
    cut = ev[rng.randrange(1, len(ev))].offset if seed % 2 == 0 else rng.randrange(1, len(raw))
    bad = tmp_path / "cut.lcm"
    bad.write_bytes(raw[:cut])
    refused_by_both(bad, task, "plan: ")
    with pytest.raises(lcmlog.LcmLogError):
        lcmlog.read_plan(bad, PCC)


def test_truncated_plan_names_the_knots(tmp_path, plan):
    """Cut after knot 39: the count of knots taken against the header's."""
    src, task = plan
    ev = lcmlog.read_log(src)
    bad = tmp_path / "cut.lcm"
    bad.write_bytes(src.read_bytes()[:ev[41].offset])
    refused_by_both(bad, task, "plan: truncated: 40 of 104 knots")


def knot_flip_line(k, at, size):
    """The runtime's reason for a flipped bit at byte `at` of knot k's message (size bytes):
    the fingerprint (0..7) and n_v (24, 25) make it another message, anything else fails its CRC."""
    if at < 8 or at in (24, 25):
        return f"plan: knot {k} does not decode as pcc.plan_knot_t with 33 values ({size} bytes)"
    return f"plan: knot {k}: its CRC does not match (damaged)"


@pytest.mark.parametrize("seed", range(8))
def test_bit_flip_in_a_knot(tmp_path, plan, seed):
    """A flipped bit in a knot's encoded message: its own CRC-32 differs, the knot is named."""
    src, task = plan
    raw = bytearray(src.read_bytes())
    ev = lcmlog.read_log(src)
    rng = random.Random(100 + seed)
    k = rng.randrange(len(ev) - 1)
    e = ev[k + 1]
    at = rng.randrange(len(e.data))
    raw[e.offset + lcmlog.EVENT_HEADER.size + len(e.channel) + at] ^= 1 << rng.randrange(8)
    bad = tmp_path / "flip.lcm"
    bad.write_bytes(bytes(raw))
    refused_by_both(bad, task, knot_flip_line(k, at, len(e.data)))
    with pytest.raises(lcmlog.LcmLogError):
        lcmlog.read_plan(bad, PCC)


@pytest.mark.parametrize("at", [3, 12, 20, 25, 293], ids=["fingerprint", "index", "s", "n_v", "crc"])
def test_bit_flip_in_each_field_of_a_knot(tmp_path, plan, at):
    src, task = plan
    raw = bytearray(src.read_bytes())
    e = lcmlog.read_log(src)[61]
    raw[e.offset + lcmlog.EVENT_HEADER.size + len(e.channel) + at] ^= 0x01
    bad = tmp_path / "flip.lcm"
    bad.write_bytes(bytes(raw))
    refused_by_both(bad, task, knot_flip_line(60, at, len(e.data)))


def test_a_missing_knot_is_a_gap(tmp_path, plan):
    src, task = plan
    ev = lcmlog.read_log(src)
    bad = rewrite(src, tmp_path / "gap.lcm", events=ev[:11] + ev[12:], header_edit={"knot_count": 103})
    refused_by_both(bad, task, "plan: gap: knot 11 where 10 was due")


def test_a_knot_too_many(tmp_path, plan):
    src, task = plan
    ev = lcmlog.read_log(src)
    bad = tmp_path / "more.lcm"
    lcmlog.write_log(bad, ev + ev[-1:])
    refused_by_both(bad, task, "plan: more than the 104 knots the header announces")


def test_knots_out_of_order(tmp_path, plan):
    """s of knot 20 that of knot 19, both CRCs made to match."""
    src, task = plan
    s19 = lcmlog.decode(KNOT_T, lcmlog.read_log(src)[20].data).s
    bad = rewrite(src, tmp_path / "order.lcm", (20, {"s": s19}))
    refused_by_both(bad, task, f"plan: knot 20 at s = {s19!r}: expected 0 first, increasing, 1 last")


def test_knot_changed_without_the_headers_crc(tmp_path, plan):
    """A knot changed with its own CRC made to match, not the header's over all knots."""
    src, task = plan
    ev = lcmlog.read_log(src)
    knot = lcmlog.decode(KNOT_T, ev[31].data)
    knot.v = list(knot.v)
    knot.v[0] += 1e-9
    ev[31].data = sealed(knot)
    bad = tmp_path / "crc.lcm"
    lcmlog.write_log(bad, ev)
    refused_by_both(bad, task, "plan: CRC of the knots is ")


def test_not_periodic_but_said_to_be(tmp_path, plan):
    """The block plan's last knot is not its first: a header that says periodic is refused."""
    src, task = plan
    bad = rewrite(src, tmp_path / "periodic.lcm", header_edit={"periodic": 1})
    refused_by_both(bad, task, "plan: periodic, but the last knot is not the first plus the winding")


@pytest.mark.parametrize("where", ["channel_length", "data_length"])
@pytest.mark.xfail(strict=True, reason="the LCM log reader prints its own 'Invalid header after log data' "
                   "line before the refusal (docs/reliability.md)")
def test_bit_flip_in_the_event_framing(tmp_path, plan, where):
    src, task = plan
    raw = bytearray(src.read_bytes())
    ev = lcmlog.read_log(src)
    raw[ev[50].offset + (23 if where == "channel_length" else 27)] ^= 1
    bad = tmp_path / "frame.lcm"
    bad.write_bytes(bytes(raw))
    refused([RT, "--plan", bad, "--arm", ARM, "--ticks", 1, "--lcm-url", "memq://"], "plan: ", "pcc-rt: ")


# v packs [q, dq/ds, d2q/ds2 (6 each), x, dx/ds, d2x/ds2 (5 each)]
@pytest.mark.parametrize("entry,value", [
    (1, float("nan")), (4, float("inf")), (6, float("-inf")), (12, float("nan")), (20, float("nan")),
    (23, float("inf")), (32, float("nan")),
], ids=["q1", "q4", "dq0", "d2q0", "x2", "dx0", "d2x4"])
def test_non_finite_knot_with_matching_crcs(tmp_path, plan, entry, value):
    src, task = plan
    bad = rewrite(src, tmp_path / "nan.lcm", (50, {"v_entry": (entry, value)}))
    refused_by_both(bad, task, "plan: knot 50: value is NaN or inf")


def test_non_finite_s_with_matching_crcs(tmp_path, plan):
    src, task = plan
    bad = rewrite(src, tmp_path / "nan_s.lcm", (7, {"s": float("nan")}))
    refused_by_both(bad, task, "plan: knot 7: value is NaN or inf")


def test_knot_of_another_size(tmp_path, plan):
    """A knot with a value more than 3 (n_q + m_x), both CRCs made to match."""
    src, task = plan
    knot = lcmlog.decode(KNOT_T, lcmlog.read_log(src)[11].data)
    bad = rewrite(src, tmp_path / "size.lcm", (10, {"n_v": knot.n_v + 1, "v": list(knot.v) + [0.0]}))
    refused_by_both(bad, task, "plan: knot 10 does not decode as pcc.plan_knot_t with 33 values (303 bytes)")


@pytest.mark.parametrize("edit", [
    {"n_joints": 4, "n_q": 8}, {"m_x": 4}, {"m_p": 3, "m_x": 9}, {"n_q": 3},
], ids=["four_joints", "m_x", "general_planar", "n_q"])
def test_wrong_dimensions(tmp_path, plan, edit):
    src, task = plan
    bad = rewrite(src, tmp_path / "dims.lcm", header_edit=edit)
    refused_by_both(bad, task, "plan: dimensions ")


def test_junk_plan_sends_nothing(tmp_path):
    junk = tmp_path / "junk.lcm"
    junk.write_bytes(b"not a plan\n")
    refused([RT, "--plan", junk, "--arm", ARM, "--ticks", 1, "--lcm-url", "memq://"], "not an LCM log", "pcc-rt: ")


def test_junk_plan_publishes_nothing_on_the_wire(tmp_path):
    """In a network namespace: lcm-logger records the group while pcc-rt refuses the plan."""
    if shutil.which("lcm-logger") is None:
        pytest.skip("lcm-logger not installed")
    junk = tmp_path / "junk.lcm"
    junk.write_bytes(b"not a plan\n")
    log = tmp_path / "wire.lcm"
    url = "udpm://239.255.76.67:7667?ttl=0"
    script = (f'. "{ROOT}/tests/netns.sh"; lcm-logger -q -f --lcm-url="{url}" "{log}" & lp=$!; '
              f'pcc_wait_subscribed $lp || exit 1; '
              f'"{RT}" --plan "{junk}" --arm "{ARM}" --ticks 1 --lcm-url "{url}"; echo "rc=$?"; '
              f'"{RT}" --plan "{junk}" --arm "{ARM}" --loopback --ticks 5 --lcm-url "{url}" > /dev/null 2>&1; '
              f'sleep 0.3; kill -INT $lp; wait $lp')
    p = subprocess.run(["sh", str(ROOT / "tools" / "netns_run.sh"), "sh", "-c", script],
                       capture_output=True, text=True, timeout=60)
    if p.returncode == 77:
        pytest.skip(p.stdout.strip())
    assert p.returncode == 0 and "rc=2" in p.stdout, p.stdout + p.stderr
    events = lcmlog.read_log(log) if log.exists() and log.stat().st_size else []
    assert [e.channel for e in events if e.channel.startswith("PCC_")] == []


@pytest.mark.parametrize("path", ARM_CORPUS, ids=[p.stem for p in ARM_CORPUS])
def test_inconsistent_arm_configuration(plan, path):
    src, _ = plan
    frag = ARM_EXPECT[path.stem]
    refused([RT, "--plan", src, "--arm", path, "--check"], frag, f"pcc-rt: {path}: ")
    refused([RT, "--plan", src, "--arm", path, "--ticks", 1, "--lcm-url", "memq://"], frag, "pcc-rt: ")
    # the simulator and check-arm read the same file with the same line
    refused([SIM, "--arm", path, "--start-plan", src, "--lcm-url", "memq://"], frag, f"pcc-sim: {path}: ")
    refused([BUILD / "bin" / "pcc-plan", "check-arm", path], frag, f"pcc-plan: {path}: ")


def test_simulator_arm_file_arguments(plan):
    src, task = plan
    refused([SIM, "--arm", ARM, "--lcm-url", "memq://"], "--arm: without --task the start is the plan's: give "
            "--start-plan PLAN.lcm", "pcc-sim: ")
    other = ROOT / "arms" / "anthropomorphic_3r_horizontal.yaml"
    refused([SIM, "--arm", other, "--task", task, "--lcm-url", "memq://"],
            f"--arm: {other} is not the arm of {task}", "pcc-sim: ")
    # a plan for another arm: the plan store's line, the field that differs
    refused([SIM, "--arm", other, "--start-plan", src, "--lcm-url", "memq://"],
            ": gravity: plan on, arm file off", f"pcc-sim: {src}: plan: made for arm 'anthropomorphic-3r' (crc ")


def test_arm_corpus_is_complete():
    assert sorted(p.stem for p in ARM_CORPUS) == sorted(ARM_EXPECT)
    def changes(a, b):  # values or keys that differ, a whole list counting once
        if isinstance(a, dict) and isinstance(b, dict):
            return sum(changes(a.get(k), b.get(k)) for k in set(a) | set(b))
        return int(a != b)

    for p in ARM_CORPUS:  # every file is the shipped arm with one change
        assert changes(arm_file.load(ARM), arm_file.load(p)) == 1, p.name


@pytest.mark.parametrize("path", ENV_CORPUS, ids=[p.stem for p in ENV_CORPUS])
def test_bad_environment_file(tmp_path, path):
    first = path.read_text().split("\n", 1)[0]
    assert first.startswith("# expect: ")
    state = tmp_path / "state.csv"
    refused([SIM, "--task", TASKS / "block_3r.yaml", "--env", path, "--log-state", state],
            first[len("# expect: "):], f"pcc-sim: {path}: ")
    assert not state.exists(), "no partial log"


def test_unrealizable_task_writes_nothing(tmp_path):
    """A task whose start the arm cannot realize: one line, exit 2, and no summary, CSV, plan or
    plot, whole or partial."""
    task = ROOT / "tests" / "infeasible" / "crank_unrealizable.yaml"
    for mode in ("init", "instantaneous"):
        rc, _, err = run_plan(mode, task, "--summary", tmp_path / "s.json", "--csv", tmp_path / "p.csv",
                              "--out", tmp_path / "p.lcm", "--plot", tmp_path / "p.png")
        assert rc == 2 and len(err.strip().splitlines()) == 1, err
        assert "outside [0.001, 10]" in err
        assert list(tmp_path.iterdir()) == []


def test_commands_file_that_cannot_be_created(tmp_path, plan):
    path, _ = plan
    refused([RT, "--plan", path, "--arm", ARM, "--feedforward", "static", "--loopback", "--ticks", 1,
             "--commands", tmp_path / "missing" / "commands.txt"], "--commands: cannot create", "pcc-rt: ")


def test_config_c_refuses_a_bad_arm_file(tmp_path):
    config_c = BUILD / "bin" / "pcc-rt-config-c"
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "arms" / "anthropomorphic_3r.yaml").read_text().replace("gain: 200", "gain: -1"))
    out = tmp_path / "config.c"
    refused([config_c, bad, out], "runtime.gain", "pcc-rt-config-c: ")
    assert not out.exists()
    refused([config_c, tmp_path / "missing.yaml", out], "cannot open", "pcc-rt-config-c: ")
