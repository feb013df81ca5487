"""Thesis chapter 2 reproduced: initial configurations (sec. 2.5.3), the instantaneous plans of
the 3R block task and the 5R tasks (sec. 2.6.1), events of the joint-norm plan (ERRATA 6)."""
import csv
import math

import pytest

from conftest import TASKS, recomputed_cost, run_plan


def deg(v):
    return [math.degrees(a) for a in v]


@pytest.mark.parametrize("psi,expect_deg,expect_qc", [
    # q0a, q0b of sec. 2.5.3 as printed (3 significant digits)
    ("0", [106, -149, 42.9], [0.187, 0.0676, 5.86]),
    ("pi", [77.3, -121, -136], [0.111, 0.0840, 7.16]),
])
def test_block_initial_configurations_match_printed_values(plan, psi, expect_deg, expect_qc):
    rc, s, _, err = plan("init", "block_3r.yaml", "--psi", psi, "--elbow", "up")
    assert rc == 0, err
    q = s["q0"]
    for got, want in zip(deg(q[:3]), expect_deg):
        # printed to 3 significant digits: half a unit in the last printed place
        assert abs(got - want) <= 0.5 * 10 ** (math.floor(math.log10(abs(want))) - 2) + 1e-9, (got, want)
    for got, want in zip(q[3:], expect_qc):
        assert abs(got - want) <= 0.5 * 10 ** (math.floor(math.log10(abs(want))) - 2) + 1e-12, (got, want)
    assert s["initial"]["task_error"] < 1e-12


@pytest.mark.parametrize("task,extra,n", [
    ("block_3r.yaml", ["--psi", "0"], 3),
    ("block_3r.yaml", ["--psi", "pi"], 3),
    ("planar_5r_particle.yaml", [], 5),
    ("planar_5r_general.yaml", [], 5),
])
def test_minimum_actuator_norm_plans_complete_without_limits(plan, task, extra, n):
    rc, s, csv_path, err = plan("instantaneous", task, *extra)
    assert rc == 0, err
    assert s["status"] == "completed"
    assert s["t_end"] == 1.0
    assert s["events"] == []  # no compliance limit reached (sec. 2.5.3, 2.6.1)
    assert s["max_task_error"] < 1e-9
    cost, t = recomputed_cost(csv_path, n)
    assert t[0] == 0.0 and t[-1] == 1.0
    # finite differences of phi on the adaptive grid vs the exact trapezoid of 1/2 |J_phi qd|^2
    assert cost == pytest.approx(s["cost"], rel=2e-3)


def test_joint_norm_plan_saturates_releases_and_stops_at_the_fold(plan):
    rc, s, csv_path, err = plan("instantaneous", "planar_5r_general_jointnorm.yaml")
    assert rc == 1, "a path that cannot reach t = 1 exits 1"
    assert s["status"] == "terminated"
    ev = s["events"]
    kinds = [(e["kind"], e["index"]) for e in ev]
    # q_c3 is index 7 in [q_p1..q_p5, q_c1..q_c5]
    assert kinds == [("saturate", 7), ("release", 7), ("singular", -1)], kinds
    # onset is start sensitive, about +-0.001 per 0.05 deg of q_p1 (ERRATA 6)
    assert ev[0]["t"] == pytest.approx(0.037, abs=2e-3)
    # the release is printed as 0.570; the exact switch of the QP is earlier by a few 1e-3
    assert ev[1]["t"] == pytest.approx(0.570, abs=5e-3)
    assert s["t_end"] == pytest.approx(0.659, abs=1e-3)
    assert ev[2]["t"] == s["t_end"]
    assert s["max_task_error"] < 1e-9
    rows = list(csv.DictReader(open(csv_path)))
    cond = [float(r["cond_J"]) for r in rows]
    # the condition number blows up at the end (Fig. 2.10): orders of magnitude above its start
    assert cond[-1] > 1e4 * cond[0]
    # while saturated, q_c3 sits exactly on its lower limit and no compliance leaves its limits
    for r in rows:
        for i in range(1, 6):
            assert 0.001 - 1e-15 <= float(r[f"q_c{i}"]) <= 10.0
        if ev[0]["t"] < float(r["t"]) < ev[1]["t"]:
            assert float(r["q_c3"]) == 0.001


def test_csv_header_and_rows(plan):
    rc, s, csv_path, err = plan("instantaneous", "block_3r.yaml")
    assert rc == 0, err
    header = open(csv_path).readline().strip().split(",")
    expect = ["t"] + [f"{g}{i}" for g in ("q_p", "q_c", "phi_p", "phi_c") for i in (1, 2, 3)]
    assert header[:len(expect)] == expect
    rows = list(csv.DictReader(open(csv_path)))
    assert len(rows) == s["samples"]
    q0 = [float(rows[0][k]) for k in expect[1:7]]
    assert q0 == pytest.approx(s["q0"], abs=1e-15)


def test_plan_and_plot_outputs(tmp_path):
    out, png = tmp_path / "block.lcm", tmp_path / "block.png"
    rc, _, err = run_plan("instantaneous", TASKS / "block_3r.yaml", "--out", out, "--plot", png)
    assert rc == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # LCM log event: sync word 0xEDA1DA01 first
    assert out.read_bytes()[:4] == bytes.fromhex("EDA1DA01")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["block.lcm", "block.png"]
