"""The roadmap from traced self-motions (pcc-plan roadmap --nodes traced; the only construction
for arms without the 3R chart): the thesis's crank counts without the chart, the 5R-VSA general
task of sec. 2.6 (n - m = 1, no chart), and what roadmap refuses."""
import json

import numpy as np
import pytest

from conftest import TASKS, run_plan


def test_crank_gamma10_without_the_chart(tmp_path):
    """The traced construction counts the thesis's 120 / 30 with the period cut after the first
    coregular value, 60 / 30 at t = 0, like the chart (planner.*TracedAgainstChart* compare them
    node by node)."""
    s, png = tmp_path / "r.json", tmp_path / "r.png"
    rc, _, err = run_plan("roadmap", TASKS / "crank_3r_gamma10.yaml", "--nodes", "traced", "--period-start",
                          "first-coregular", "--summary", s, "--plot", png)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert r["node_source"] == "traced" and r["roadmap_status"] == "ok"
    assert (r["routes"], r["cyclic_routes"], r["routes_cut_at_0"]) == (120, 30, 60)
    assert sum(c["feasible"] for c in r["coregular_values"]) == 16
    assert r["coordinate"] == "end-effector orientation"
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert "roadmap: " in err  # progress on stderr


def test_planar_5r_general_roadmap(tmp_path):
    """sec. 2.6's general task: 5R-VSA, position, orientation and the full 3 x 3 compliance,
    n - m = 10 - 9 = 1. Every coregular value is a singular configuration on the task, inside the
    joint limits; every node lies in [0, 1]; routes run from t = 0 to t = 1."""
    s, dot, png = tmp_path / "r.json", tmp_path / "r.dot", tmp_path / "r.png"
    rc, _, err = run_plan("roadmap", TASKS / "planar_5r_general.yaml", "--summary", s, "--dot", dot, "--plot", png)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert r["node_source"] == "traced" and r["roadmap_status"] == "ok" and r["status"] == "completed"
    assert "elbow" not in r and r["coordinate"] == "q_p1"
    assert r["routes"] >= 1 and r["homotopy_classes"] == r["routes"]  # free boundary conditions
    assert r["node_kinds"]["start"] >= 1 and r["node_kinds"]["end"] >= 1
    feasible = [c for c in r["coregular_values"] if c["feasible"]]
    assert feasible and r["node_kinds"]["singularity"] >= 2 * len(feasible)
    assert all(0.0 < c["t"] < 1.0 and len(c["q"]) == 10 for c in r["coregular_values"])
    # the singular joint angles inside the joint limits of the arm file (+-pi unless given)
    assert all(np.all(np.abs(c["q"][:5]) <= np.pi + 1e-9) for c in feasible)
    assert dot.read_text().startswith('digraph "planar_5r_general"')
    assert png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("args,message", [
    (["planar_4r_particle.yaml"], "roadmap: expected one degree of redundancy (n - m = 1), got n - m = 3 (n = 8, m = 5)"),
    (["planar_5r_general.yaml", "--nodes", "sweep"], "--nodes sweep needs the 3R chart (3R arm, particle task), got 5 joints"),
    (["planar_5r_general.yaml", "--period-start", "0.5"], "--period-start: expected a closed task (x(1) = x(0)), got"),
    (["crank_3r_gamma2.yaml", "--nodes", "chart"], "--nodes: expected sweep, boundary-edges or traced, got 'chart'"),
    (["rik_3r_task1.yaml", "--nodes", "traced"], "roadmap: traced self-motions are for compliance tasks"),
])
def test_roadmap_refuses_in_one_line(tmp_path, args, message):
    s = tmp_path / "r.json"
    rc, _, err = run_plan("roadmap", TASKS / args[0], *args[1:], "--summary", s)
    assert rc == 2, err
    assert len(err.strip().splitlines()) == 1 and message in err
    assert not s.exists()


def test_planar_5r_general_global(tmp_path):
    """The bb-algorithm over the traced roadmap of sec. 2.6's general task. Measured: 6 classes, the
    best (class 3) at 2.396480 on the finest spline (129 nodes), the cost a 200-start multistart
    reaches at best (`make bench` runs both side by side); the next class costs 3.121991 (bound)."""
    s = tmp_path / "g.json"
    rc, _, err = run_plan("global", TASKS / "planar_5r_general.yaml", "--summary", s)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert r["status"] == "completed" and r["node_source"] == "traced"
    assert (r["routes"], r["homotopy_classes"]) == (6, 6)
    assert r["cost"] == pytest.approx(2.396480, abs=1e-5) and r["polished_nodes"] == 129
    assert r["upper_bound"] >= r["cost"]
    assert sum(c["feasible"] for c in r["coregular_values"]) == 10
    # every class is accounted for: deformed, culled by its bound, or failed with a reason
    assert len(r["locally_optimal"]) + len(r["culled_routes"]) + len(r["failed_routes"]) == 6
    assert all(f["reason"] for f in r["failed_routes"])
    # certified: the classes whose deformation fails near t = 0.417 (their one sub-task, the whole
    # task, too) are bounded by the windows of it that deform, all above the best cost
    assert r["certified"] is True and r["best_bound_gap"] == 0 and r["bound_violations"] == 0
    assert r["classes_deformed"] + r["classes_culled_by_bound"] == 6 and r["classes_unresolved"] == 0
    assert len(r["culled_routes"]) == 5 and not r["failed_routes"]
    for o in r["culled_routes"]:
        assert o["lower_bound"] > r["cost"] * (1 + 1e-3)
    assert "global (certified)" in r["initial"]["method"]
    assert "global: " in err and "sub-tasks" in err  # progress


def test_global_needs_one_degree_of_redundancy(tmp_path):
    s = tmp_path / "g.json"
    rc, _, err = run_plan("global", TASKS / "planar_4r_particle.yaml", "--summary", s)
    assert rc == 2, err
    assert len(err.strip().splitlines()) == 1
    assert "global: expected one degree of redundancy (n - m = 1), got n - m = 3" in err
    assert not s.exists()
