"""tools/demo_report.py on synthetic run logs with known answers (encoded with the generated types,
written with tools/lcmlog.py around a real plan of pcc-plan, played tick by tick by pcc-rt
--plan-samples), and its refusals of bad input: one line, exit 2, nothing half written."""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import lcm
import pytest

from conftest import BUILD

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import lcmlog  # noqa: E402

ARM = ROOT / "arms" / "anthropomorphic_3r.yaml"
REPORT = ROOT / "tools" / "demo_report.py"
STATUS_T = lcmlog.load_types(BUILD).rt_status_t
INIT, RUN, HOLD = STATUS_T.STATE_INIT, STATUS_T.STATE_RUN, STATUS_T.STATE_HOLD


@pytest.fixture
def types(lcm_types):
    return lcm_types


@pytest.fixture(scope="module")
def plan(block_plan):
    """(plan.lcm, the plan at each tick as the runtime plays it)."""
    return block_plan[0], lcmlog.plan_samples(block_plan[0], ARM, BUILD)


class Log:
    """Events in order, encoded as pcc-rt and pcc-sim would send them."""

    def __init__(self, types):
        self.types, self.events, self.seq = types, [], 0

    def add(self, channel, type_name, **fields):
        msg = getattr(self.types, type_name)()  # fields not given are zero
        for k, v in fields.items():
            setattr(msg, k, v)
        self.events.append(lcm.Event(len(self.events), 1000 * len(self.events), channel, msg.encode()))

    def tick(self, tick, state, plan_index, phi, q_ref, compute=0, late=0, misses=0, stale=0, reason=0,
             scale=1.0, scaled=0):
        self.add("PCC_RT_STATUS", "rt_status_t", utime=1000 * tick, tick=tick, plan_index=plan_index,
                 state=state, reason=reason, compute_us=compute, late_us=late, deadline_misses=misses,
                 stale_ticks=stale, task_scale=scale, scaled_ticks=scaled)
        self.add("PCC_ACTUATOR_CMD", "actuator_cmd_t", utime=1000 * tick, tick=tick, n_q=6, state=state,
                 phi=padded(phi), q_ref=padded(q_ref))

    def state(self, q, p, cmd_tick=-1):
        """A joint state and its contact; cmd_tick: the command the plant integrated with."""
        self.seq += 1
        self.add("PCC_JOINT_STATE", "joint_state_t", utime=1000 * self.seq, seq=self.seq, n_q=6, q=padded(q))
        self.add("PCC_SIM_CONTACT", "sim_contact_t", utime=1000 * self.seq, seq=self.seq, p=list(p),
                 cmd_tick=cmd_tick)

    def write(self, path):
        lcmlog.write_log(path, self.events)
        return path


def padded(v, n=16):
    return list(v) + [0.0] * (n - len(v))


def run_log(types, samples, path):
    """Four ticks: INIT, then RUN through plan ticks 0..2 (each RUN tick targets the next one).
    Known answers: timing of ticks 1..3, contacts 1e-3 at most off the targeted sample's x, one
    command with a VSA position past pi/2 and one with a NaN, a probe 2 % off the plan's C_x, tick 2
    scaled to 0.25."""
    log = Log(types)
    log.state(samples[0].q, [1.0, 1.0])  # before any command: excluded and counted
    offsets = [(6e-4, 8e-4), (0.0, 5e-4), (-8e-4, -6e-4), (2e-4, 0.0)]
    timing = [(0, 0), (5, 10), (100, 3000), (7, 20)]  # (compute_us, late_us) of ticks 0..3
    for tick in range(4):
        state, k = (INIT, 0) if tick == 0 else (RUN, tick - 1)
        target = 0 if tick == 0 else k + 1
        phi, q = list(samples[target].phi), samples[target].q
        if tick == 2:
            phi[3] = 1.6  # phi_c1 beyond vsa.phi's pi/2
        if tick == 3:
            phi[0] = math.nan
        log.tick(tick, state, k, phi, q, *timing[tick], misses=1 if tick >= 2 else 0,
                 scale=0.25 if tick == 2 else 1.0, scaled=1 if tick >= 2 else 0)  # tick 2 scaled
        x = samples[target].x
        log.state(samples[target].q, [x[0] + offsets[tick][0], x[1] + offsets[tick][1]], cmd_tick=tick)
        if tick == 2:
            c = [1.02 * v for v in x[2:5]]
            log.add("PCC_PROBE_RESULT", "probe_result_t", utime=3000, seq=1, m_p=2, c_x=padded(c, 6),
                    c_x_ref=padded(x[2:5], 6), error_rel=0.015)
    return log.write(path)


def link_loss_log(types, samples, path):
    """States until tick 5, then none: RUN with a growing stale count, HOLD at tick 25 (20 after
    the last state), the command held."""
    log = Log(types)
    for tick in range(31):
        if tick <= 5:
            log.state(samples[tick].q, samples[tick].x[:2], cmd_tick=tick - 1)
        k = min(tick, 24)
        state = RUN if tick < 25 else HOLD
        stale = 0 if tick <= 5 else tick - 5
        log.tick(tick, state, k, samples[k + 1].phi, samples[k + 1].q, stale=stale,
                 reason=1 if tick >= 25 else 0)
    return log.write(path)


def report(*args, cwd=None):
    p = subprocess.run([sys.executable, str(REPORT), *map(str, args)], capture_output=True, text=True,
                       timeout=300, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


def test_known_answers(plan, types, tmp_path):
    plan_path, samples = plan
    log = run_log(types, samples, tmp_path / "run.lcm")
    loss = link_loss_log(types, samples, tmp_path / "loss.lcm")
    out = tmp_path / "out"
    out.mkdir()
    rc, stdout, err = report("--log", log, "--plan", plan_path, "--arm", ARM, "--link-loss-log", loss,
                             "--out-dir", out)
    assert rc == 0, err
    assert stdout.startswith("demo_report: 4 ticks, 1 deadline misses")
    r = json.loads((out / "report.json").read_text())
    assert r["ticks"] == 4 and r["ticks_missing"] == 0
    assert r["plan"] == {"arm": "anthropomorphic-3r", "n_q": 6, "m_x": 5, "dt_us": 1000, "knot_count": 104,
                         "bytes": plan_path.stat().st_size, "periodic": False, "turns": 1}
    assert r["plan"]["bytes"] == 35877
    assert r["timing_samples"] == 3  # tick 0 reports no previous tick
    assert (r["compute_us_median"], r["compute_us_p99"], r["compute_us_max"]) == (7, 100, 100)
    assert (r["late_wakeups_p99_us"], r["late_us_max"]) == (3000, 3000)
    assert r["deadline_misses"] == 1
    assert (r["scaled_ticks"], r["task_scale_min"]) == (1, 0.25)
    # second differences at ticks 1 and 2 of the commands above (tick t sends sample t's phi;
    # phi_c1 = 1.6 at tick 2, phi_p1 = NaN at tick 3, which is left out)
    phis = [list(samples[k].phi) for k in range(4)]
    phis[2][3], phis[3][0] = 1.6, math.nan
    d2 = [(abs(phis[k + 1][i] - 2 * phis[k][i] + phis[k - 1][i]), k, i) for k in (1, 2) for i in range(6)]
    value, tick, index = max(d for d in d2 if math.isfinite(d[0]))
    assert (r["command_phi_d2_max"]["tick"], r["command_phi_d2_max"]["index"]) == (tick, index)
    assert r["command_phi_d2_max"]["value"] == pytest.approx(value, abs=1e-15)
    assert r["plan_phi_d2_max"]["value"] < 1e-3  # the block plan is smooth at 1 kHz
    assert r["commands"] == 4 and r["commands_out_of_range"] == 2
    assert r["command_ref_vs_plan_q_max"] == 0.0  # every command targets the sample chosen here
    assert r["max_ee_pos_err"] == pytest.approx(1e-3, abs=1e-12)
    assert r["ee_pos_err_rms"] == pytest.approx(math.sqrt((2e-6 + 0.25e-6 + 0.04e-6) / 4), abs=1e-12)
    assert (r["ee_contacts"], r["ee_contacts_compared"], r["ee_contacts_before_first_command"],
            r["ee_contacts_without_status"]) == (5, 4, 1, 0)
    assert r["compliance_probes"] == 1
    assert r["compliance_probe_rel_err"] == pytest.approx(0.02, abs=1e-12)
    assert r["compliance_probe_rel_err_sim"] == 0.015
    assert r["probes"][0]["plan_index"] == 2 and r["probes"][0]["tick"] == 2
    assert r["hold_ticks_after_link_loss"] == 20
    ll = r["link_loss"]
    assert (ll["last_state_tick"], ll["hold_tick"], ll["stale_ticks_at_hold"], ll["hold_reason"]) == (5, 25, 20, "stale")
    assert ll["hold_command_change_max"] == 0.0 and ll["final_state"] == "HOLD"
    fs = r["final_state"]
    assert (fs["runtime"], fs["tick"], fs["plan_index"]) == ("RUN", 3, 2)
    assert fs["plant_q"] == list(samples[3].q[:6])
    assert fs["plant_ee"] == [samples[3].x[0] + 2e-4, samples[3].x[1]]
    assert r["channels"] == {"PCC_ACTUATOR_CMD": 4, "PCC_RT_STATUS": 4, "PCC_JOINT_STATE": 5,
                             "PCC_SIM_CONTACT": 5, "PCC_PROBE_RESULT": 1}
    assert sorted(os.listdir(out)) == ["actuator_cmd.png", "ee_path.png", "report.json", "timing.png"]
    for png in r["plots"]:
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_directory_input(plan, types, tmp_path):
    plan_path, samples = plan
    run_log(types, samples, tmp_path / "run.lcm")
    (tmp_path / "plan.lcm").write_bytes(plan_path.read_bytes())
    (tmp_path / "arm.yaml").write_text(ARM.read_text())
    rc, _, err = report(tmp_path, "--no-plots")
    assert rc == 0, err
    r = json.loads((tmp_path / "report.json").read_text())
    assert r["hold_ticks_after_link_loss"] is None and r["link_loss"] is None and r["plots"] == []


def test_help():
    rc, out, _ = report("--help")
    assert rc == 0 and out.startswith("usage: demo_report.py")


def test_bad_input_is_one_line_and_leaves_the_old_report(plan, types, tmp_path):
    plan_path, samples = plan
    log = run_log(types, samples, tmp_path / "run.lcm")
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.json").write_text("old\n")
    raw = log.read_bytes()
    bad = tmp_path / "bad.lcm"
    at = lcmlog.read_log(log)[1].offset
    bad.write_bytes(raw[:at] + bytes([raw[at] ^ 0xFF]) + raw[at + 1:])  # event 1's sync word
    cut = tmp_path / "cut.lcm"
    lcmlog.write_log(cut, lcmlog.read_log(plan_path)[:41])
    other_arm = tmp_path / "other.yaml"
    other_arm.write_text(ARM.read_text().replace("name: anthropomorphic-3r ", "name: other-3r "))
    cases = [
        (["--plan", plan_path, "--arm", ARM, "--out-dir", out], "demo_report: --log: required (or give DIR; see --help)"),
        (["--log", bad, "--plan", plan_path, "--arm", ARM, "--out-dir", out],
         f"demo_report: {bad}: event 1 at byte {at}: sync word 0x12a1da01, expected 0xeda1da01"),
        (["--log", tmp_path / "none.lcm", "--plan", plan_path, "--arm", ARM, "--out-dir", out],
         f"demo_report: {tmp_path / 'none.lcm'}: cannot read (No such file or directory)"),
        (["--log", log, "--plan", log, "--arm", ARM, "--out-dir", out],
         f"demo_report: {log}: first event on PCC_JOINT_STATE, expected PCC_PLAN_HEADER"),
        (["--log", log, "--plan", plan_path, "--arm", other_arm, "--out-dir", out],
         f"demo_report: {plan_path}: plan for arm 'anthropomorphic-3r' with 3 joints, {other_arm} is 'other-3r' with 3"),
        (["--log", log, "--plan", cut, "--arm", ARM, "--out-dir", out],
         f"demo_report: {cut}: 40 knots, the header says 104"),
        (["--log", log, "--plan", plan_path, "--arm", ARM, "--out-dir", out, "--turns", "2"],
         f"demo_report: pcc-rt: --turns: {plan_path} holds a plan that is not periodic "
         "(it plays its 1 passes)"),
        (["--log", log, "--plan", plan_path, "--arm", log, "--out-dir", out], f"demo_report: {log}: not YAML"),
        (["--log", log, "--plan", plan_path, "--arm", ARM, "--out-dir", tmp_path / "nowhere"],
         f"demo_report: {tmp_path / 'nowhere'}: not a directory"),
        (["--log", log, "--plan", plan_path, "--arm", ARM, "--out-dir", out, "--frobnicate"],
         "demo_report: unrecognized arguments: --frobnicate (see --help)"),
        (["--log", log, "--plan", plan_path, "--arm", ARM, "--out-dir", out, "--link-loss-log", log],
         "demo_report: link-loss log: no PCC_RT_STATUS after the last joint state"),
    ]
    for args, start in cases:
        rc, stdout, err = report(*args)
        assert rc == 2, (args, err)
        assert stdout == "" and err.count("\n") == 1 and err.startswith(start), (args, err)
        assert (out / "report.json").read_text() == "old\n"
        assert os.listdir(out) == ["report.json"]  # no plot and no temporary file left
