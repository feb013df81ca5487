"""The exported plan checked against joint rate bounds (execution.joint_rate): where the bounds
admit only part of the task velocity the plan is reported not realizable at its speed."""
import json

import pytest

from conftest import TASKS, run_plan

RATES = "joint_rate: {angle: 0.1, compliance: 5}"


def task_with(tmp_path, execution, name="task.yaml"):
    text = (TASKS / "block_3r.yaml").read_text()
    old = "execution: {duration_s: 10, rate_hz: 1000}"
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, "execution: {" + execution + "}"))
    return path


def export(tmp_path, task):
    summary = tmp_path / (task.stem + ".json")
    rc, _, err = run_plan("instantaneous", task, "--out", tmp_path / (task.stem + ".lcm"), "--summary", summary)
    data = json.loads(summary.read_text()) if summary.exists() else None
    return rc, data, err


@pytest.fixture(scope="module")
def tight(tmp_path_factory):
    d = tmp_path_factory.mktemp("rates")
    rc, s, err = export(d, task_with(d, "duration_s: 10, rate_hz: 1000, " + RATES, "tight.yaml"))
    assert rc == 0, err
    return s, err


def test_tight_rates_are_reported_as_scaled_events(tight):
    s, err = tight
    r = s["plan"]["joint_rate"]
    assert r["angle"] == 0.1 and r["compliance"] == 5.0
    assert not r["realizable_at_speed"]
    assert 0.0 < r["min_scale"] < 1.0
    assert r["scaled_samples"] > 0
    assert sum(e["samples"] for e in r["events"]) == r["scaled_samples"]
    assert all(e["kind"] == "scaled" and e["tau_start"] <= e["tau_end"] for e in r["events"])
    assert min(e["min_scale"] for e in r["events"]) == r["min_scale"]
    assert r["plan_rate_max"] > 1.0  # the plan's own velocity is over the bounds there
    assert "not realizable at its speed" in err and "slow the task by" in err


def test_twice_the_duration_admits_twice_the_fraction(tight, tmp_path):
    # J qd = s x_dot inside a box of rates is homogeneous: half the task velocity, twice the scale
    s10 = tight[0]["plan"]["joint_rate"]
    rc, s, err = export(tmp_path, task_with(tmp_path, "duration_s: 20, rate_hz: 1000, " + RATES))
    assert rc == 0, err
    s20 = s["plan"]["joint_rate"]
    assert s20["min_scale"] == pytest.approx(min(1.0, 2.0 * s10["min_scale"]), rel=1e-6)
    assert s20["t_min_scale"] == pytest.approx(s10["t_min_scale"], abs=1e-9)
    assert s20["scaled_samples"] < s10["scaled_samples"]


def test_loose_rates_and_no_rates(tmp_path):
    rc, s, err = export(tmp_path, task_with(tmp_path, "duration_s: 10, rate_hz: 1000, "
                                            "joint_rate: {angle: 100, compliance: 1000}", "loose.yaml"))
    assert rc == 0, err
    r = s["plan"]["joint_rate"]
    assert r["realizable_at_speed"] and r["scaled_samples"] == 0 and r["min_scale"] == 1.0 and r["events"] == []
    assert r["plan_rate_max"] < 1.0
    assert "not realizable" not in err
    rc, s, err = export(tmp_path, task_with(tmp_path, "duration_s: 10, rate_hz: 1000", "none.yaml"))
    assert rc == 0, err
    assert "joint_rate" not in s["plan"]


@pytest.mark.parametrize("rates, message", [
    ("joint_rate: {angle: -1}", "execution.joint_rate.angle: must be > 0, got -1"),
    ("joint_rate: {angle: 1, speed: 2}", "execution.joint_rate"),
    ("joint_rate: {compliance: nan}", "execution.joint_rate.compliance"),
])
def test_bad_joint_rates(tmp_path, rates, message):
    task = task_with(tmp_path, "duration_s: 10, rate_hz: 1000, " + rates)
    rc, s, err = export(tmp_path, task)
    assert rc == 2 and s is None
    lines = err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], err
    assert not (tmp_path / "task.lcm").exists()
