"""Bad input to pcc-rt and pcc-sim (docs/reliability.md): damaged plans made here from a pcc-plan
output with fixed seeds (truncated, bit-flipped, NaN / inf re-encoded with a matching CRC, wrong
dimensions), arm files with inconsistent limits (tests/bad_input/arm/) and bad
environment files (tests/bad_input/env/). Each gives one line on stderr and exit status 2 from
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
HEADER_T, SAMPLE_T = PCC.plan_header_t, PCC.plan_sample_t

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
}


def run(*args):
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    """A 0.3 s block plan (301 samples) and its task file."""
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


def rewrite(src, dst, sample_edit=None, header_edit=None):
    """The plan with sample (index, field, entry, value) changed, re-encoded, and the header's
    CRC made to match the new samples: only the value checks can catch it."""
    ev = lcmlog.read_log(src)
    if sample_edit:
        k, field, i, v = sample_edit
        s = lcmlog.decode(SAMPLE_T, ev[k + 1].data)
        values = list(getattr(s, field))
        values[i] = v
        setattr(s, field, values)
        ev[k + 1].data = s.encode()
    h = lcmlog.decode(HEADER_T, ev[0].data)
    for name, v in (header_edit or {}).items():
        setattr(h, name, v)
    crc = 0
    for e in ev[1:]:
        crc = zlib.crc32(e.data, crc)
    h.samples_crc32 = crc - (1 << 32) if crc >= 1 << 31 else crc
    ev[0].data = h.encode()
    lcmlog.write_log(dst, ev)
    return dst


@pytest.mark.parametrize("seed", range(6))
def test_truncated_plan(tmp_path, plan, seed):
    src, task = plan
    raw = src.read_bytes()
    ev = lcmlog.read_log(src)
    rng = random.Random(seed)
    # at an event boundary (a whole number of samples) or anywhere
    cut = ev[rng.randrange(1, len(ev))].offset if seed % 2 == 0 else rng.randrange(1, len(raw))
    bad = tmp_path / "cut.lcm"
    bad.write_bytes(raw[:cut])
    refused_by_both(bad, task, "plan: ")
    with pytest.raises(lcmlog.LcmLogError):
        lcmlog.read_plan(bad, PCC)


@pytest.mark.parametrize("seed", range(8))
def test_bit_flip_in_a_sample(tmp_path, plan, seed):
    """A flipped bit in a sample's encoded message: the samples' CRC-32 differs."""
    src, task = plan
    raw = bytearray(src.read_bytes())
    ev = lcmlog.read_log(src)
    rng = random.Random(100 + seed)
    e = ev[rng.randrange(1, len(ev))]
    pos = e.offset + lcmlog.EVENT_HEADER.size + len(e.channel) + rng.randrange(len(e.data))
    raw[pos] ^= 1 << rng.randrange(8)
    bad = tmp_path / "flip.lcm"
    bad.write_bytes(bytes(raw))
    line = refused([RT, "--plan", bad, "--arm", ARM, "--ticks", 1, "--lcm-url", "memq://"], "plan: ", "pcc-rt: ")
    assert "CRC" in line or "sample" in line or "fingerprint" in line, line
    refused([SIM, "--task", task, "--start-plan", bad, "--timeout", 0.1], "plan: ", "pcc-sim: ")


@pytest.mark.parametrize("where", ["channel_length", "data_length"])
@pytest.mark.xfail(strict=True, reason="the LCM log reader prints its own 'Invalid header after log data' "
                   "line before the refusal (docs/reliability.md)")
def test_bit_flip_in_the_event_framing(tmp_path, plan, where):
    src, task = plan
    raw = bytearray(src.read_bytes())
    ev = lcmlog.read_log(src)
    raw[ev[150].offset + (23 if where == "channel_length" else 27)] ^= 1
    bad = tmp_path / "frame.lcm"
    bad.write_bytes(bytes(raw))
    refused([RT, "--plan", bad, "--arm", ARM, "--ticks", 1, "--lcm-url", "memq://"], "plan: ", "pcc-rt: ")


@pytest.mark.parametrize("field,entry,value", [
    ("q", 1, float("nan")), ("q", 4, float("inf")), ("q_dot", 0, float("-inf")), ("x", 2, float("nan")),
    ("x_dot", 0, float("inf")), ("phi", 5, float("nan")),
])
def test_non_finite_sample_with_a_matching_crc(tmp_path, plan, field, entry, value):
    src, task = plan
    bad = rewrite(src, tmp_path / "nan.lcm", (150, field, entry, value))
    refused_by_both(bad, task, "plan: sample 150: value is NaN or inf")


def test_non_zero_past_the_dimensions(tmp_path, plan):
    src, task = plan
    bad = rewrite(src, tmp_path / "past.lcm", (10, "q", 10, 0.5))
    refused_by_both(bad, task, "plan: sample 10: non-zero entry past n_q / m_x")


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
