"""Global planning on the thesis crank task (sec. 4.6): the roadmap of the RIKC solution surface
and the multi-start baseline with periodic boundary conditions."""
import csv
import json

import numpy as np
import pytest

from conftest import TASKS, recomputed_cost, run_plan

# the culling slack: sub-task and class costs are spline quadratures on different nodes
BOUND_TOL = 1e-3


def test_crank_gamma2_roadmap_counts_routes(tmp_path):
    s, dot, png = tmp_path / "r.json", tmp_path / "r.dot", tmp_path / "r.png"
    rc, _, err = run_plan("roadmap", TASKS / "crank_3r_gamma2.yaml", "--summary", s, "--dot", dot, "--plot", png)
    assert rc == 0, err
    r = json.loads(s.read_text())
    # sec. 4.6.2: 9 routes complete the task, 5 of them cyclic
    assert r["routes"] == 9
    assert r["cyclic_routes"] == 5
    assert r["homotopy_classes"] == 5  # periodic boundary conditions
    assert sum(c["feasible"] for c in r["coregular_values"]) == 4
    assert dot.read_text().startswith('digraph "crank_3r_gamma2"')
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_crank_gamma10_roadmap_counts_routes(tmp_path):
    s = tmp_path / "r.json"
    rc, _, err = run_plan("roadmap", TASKS / "crank_3r_gamma10.yaml", "--summary", s)
    assert rc == 0, err
    r = json.loads(s.read_text())
    # sec. 4.6.2 prints 30 cyclic routes (and 120 routes; docs/global_planning.md: why 60 here)
    assert r["cyclic_routes"] == 30
    assert r["routes"] == 60
    # every feasible region continues to both task ends: no region starts or ends inside
    assert "birth" not in r["node_kinds"] and "death" not in r["node_kinds"]
    assert sum(c["feasible"] for c in r["coregular_values"]) == 16


def test_crank_gamma10_routes_depend_on_where_the_period_is_cut(tmp_path):
    """sec. 4.3: a closed task may start anywhere, a coregular value included. On the roadmap's
    own graph the cyclic count is the same for every cut, the total is not: cut just after the
    first coregular value (t = 0.18147) the thesis's 120 routes, 30 cyclic; at t = 0 60 / 30."""
    s = tmp_path / "r.json"
    rc, _, err = run_plan("roadmap", TASKS / "crank_3r_gamma10.yaml", "--period-start", "first-coregular",
                          "--summary", s)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert (r["routes"], r["cyclic_routes"], r["routes_cut_at_0"]) == (120, 30, 60)
    first = min(c["t"] for c in r["coregular_values"] if c["feasible"])
    assert first == pytest.approx(0.18147, abs=1e-5) and first < r["period_start"] < 0.18372
    assert "period cut at t = " in err
    # the table of cuts: consecutive intervals of [0, 1], 30 cyclic routes in every one
    cuts = r["cuts"]
    assert cuts[0]["t"][0] == 0.0 and cuts[-1]["t"][1] == 1.0
    assert all(a["t"][1] == b["t"][0] for a, b in zip(cuts, cuts[1:]))
    assert {c["cyclic_routes"] for c in cuts} == {30}
    assert cuts[0]["routes"] == 60 and cuts[-1]["routes"] == 60
    at = [c for c in cuts if c["t"][0] < r["period_start"] < c["t"][1]]
    assert len(at) == 1 and at[0]["routes"] == 120 and at[0]["t"][0] == pytest.approx(0.17985, abs=1e-5)
    # an explicit cut inside the same interval counts the same, one at t = 0 the default's
    for cut, counts in ((0.1815, (120, 30)), (0.25, (60, 30)), (0, (60, 30))):
        rc, _, err = run_plan("roadmap", TASKS / "crank_3r_gamma10.yaml", "--period-start", str(cut), "--summary", s)
        assert rc == 0, err
        c = json.loads(s.read_text())
        assert (c["routes"], c["cyclic_routes"]) == counts and c["period_start"] == cut


def test_crank_gamma2_period_cut(tmp_path):
    """gamma = 2's 9 / 5 is the count at t = 0; cyclic 5 for every cut."""
    s = tmp_path / "r.json"
    rc, _, err = run_plan("roadmap", TASKS / "crank_3r_gamma2.yaml", "--period-start", "0", "--summary", s)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert (r["routes"], r["cyclic_routes"], r["period_start"]) == (9, 5, 0.0)
    assert {c["cyclic_routes"] for c in r["cuts"]} == {5} and r["cuts"][0]["routes"] == 9


@pytest.mark.parametrize("mode,task,value,message", [
    ("roadmap", "block_3r.yaml", "0.5", "--period-start: expected a closed task (x(1) = x(0)), got"),
    ("roadmap", "crank_3r_gamma2.yaml", "1", "--period-start: expected a t in [0, 1) or first-coregular"),
    ("roadmap", "crank_3r_gamma2.yaml", "nan", "--period-start: expected a t in [0, 1) or first-coregular"),
    ("roadmap", "rik_3r_task1.yaml", "0", "--period-start are for compliance tasks"),
    ("global", "crank_3r_gamma2.yaml", "0", "--period-start goes with the roadmap mode"),
])
def test_bad_period_start_is_one_line(tmp_path, mode, task, value, message):
    s = tmp_path / "r.json"
    rc, _, err = run_plan(mode, TASKS / task, "--period-start", value, "--summary", s)
    assert rc == 2, err
    assert len(err.strip().splitlines()) == 1 and message in err
    assert not s.exists()



def test_crank_gamma2_multistart_periodic_optimum(tmp_path):
    s, c = tmp_path / "m.json", tmp_path / "m.csv"
    rc, _, err = run_plan("multistart", TASKS / "crank_3r_gamma2.yaml", "--starts", "12", "--summary", s, "--csv", c)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert r["status"] == "completed"
    # the thesis's globally optimal cyclic path costs 7.90 (ERRATA 7)
    assert r["cost"] == pytest.approx(7.90, rel=0.01)
    costs = [o["cost"] for o in r["locally_optimal"]]
    assert costs == sorted(costs) and costs[0] == r["cost"]
    check_periodic_csv(c, r["cost"])


def check_periodic_csv(c, cost):
    """The CSV path realizes the task to 1e-6, keeps the compliance limits at every sample, closes
    on itself (joint angles modulo 2 pi), and its recomputed cost equals the reported one."""
    rows = list(csv.DictReader(open(c)))
    t = np.array([float(x["t"]) for x in rows])
    assert t[0] == 0.0 and t[-1] == 1.0 and np.all(np.diff(t) > 0)
    assert max(float(x["task_error"]) for x in rows) < 1e-6
    for x in rows:
        for i in (1, 2, 3):
            assert 0.001 <= float(x[f"q_c{i}"]) <= 10.0
    q0 = np.array([float(rows[0][f"q_p{i}"]) for i in (1, 2, 3)])
    q1 = np.array([float(rows[-1][f"q_p{i}"]) for i in (1, 2, 3)])
    assert np.allclose(np.remainder(q1 - q0 + np.pi, 2 * np.pi) - np.pi, 0.0, atol=1e-9)
    recomputed, _ = recomputed_cost(c, 3)
    assert recomputed == pytest.approx(cost, rel=5e-3)


def test_crank_gamma2_global_over_the_roadmap(tmp_path):
    s, c, png = tmp_path / "g.json", tmp_path / "g.csv", tmp_path / "surface.png"
    rc, _, err = run_plan("global", TASKS / "crank_3r_gamma2.yaml", "--summary", s, "--csv", c, "--plot", png,
                          "--out", tmp_path / "g.lcm")
    assert rc == 0, err
    assert png.read_bytes()[:4] == b"\x89PNG"
    r = json.loads(s.read_text())
    assert r["homotopy_classes"] == 5
    # the best class holds the thesis's optimum 7.90 (ERRATA 7)
    assert r["cost"] == pytest.approx(7.90, rel=0.01)
    check_periodic_csv(c, r["cost"])
    opt = r["locally_optimal"]
    assert r["cost"] == min(o["cost"] for o in opt)
    assert r["best_route"] == opt[0]["route"]
    assert 0 <= r["best_class"] < 5 and r["plan"]["knots"] > 0
    # every class is deformed, culled by its lower bound or reported as failed; certified: none failed
    assert len(opt) + len(r["culled_routes"]) + len(r["failed_routes"]) == 5
    assert r["certified"] is True and r["best_bound_gap"] == 0 and not r["failed_routes"]
    assert r["classes_deformed"] == len(opt) and r["classes_culled_by_bound"] == len(r["culled_routes"])
    assert r["promising_classes"] <= len(opt)
    assert r["upper_bound"] >= r["cost"]
    # the lower bound of a class (sum of sub-task optima) never exceeds its locally optimal cost
    for o in opt:
        assert o["lower_bound"] <= o["cost"] * (1 + BOUND_TOL)
    for o in r["culled_routes"]:
        assert o["lower_bound"] > r["cost"] * (1 + BOUND_TOL)


def test_crank_gamma2_global_deforms_every_class(tmp_path):
    s = tmp_path / "g.json"
    rc, _, err = run_plan("global", TASKS / "crank_3r_gamma2.yaml", "--all-classes", "--summary", s)
    assert rc == 0, err
    r = json.loads(s.read_text())
    # all five cyclic classes (Table 4.1) reach a locally optimal path: the exhaustive best is
    # the certified run's (which deforms one class and culls four)
    assert len(r["locally_optimal"]) == 5 and not r["culled_routes"] and not r["failed_routes"]
    assert r["cost"] == pytest.approx(7.90, rel=0.01)
    for o in r["locally_optimal"]:
        assert o["lower_bound"] <= o["cost"] * (1 + BOUND_TOL)
        assert o["promising"] == (o["lower_bound"] <= r["cost"] * (1 + BOUND_TOL))
    rc, _, err = run_plan("global", TASKS / "crank_3r_gamma2.yaml", "--summary", tmp_path / "c.json")
    assert rc == 0, err
    c = json.loads((tmp_path / "c.json").read_text())
    assert c["certified"] is True and c["classes_deformed"] < 5 and c["classes_culled_by_bound"] >= 1
    assert c["cost"] == pytest.approx(r["cost"], rel=1e-9)


def test_crank_gamma10_global_over_the_roadmap(tmp_path):
    s, c = tmp_path / "g.json", tmp_path / "g.csv"
    rc, _, err = run_plan("global", TASKS / "crank_3r_gamma10.yaml", "--summary", s, "--csv", c)
    assert rc == 0, err
    r = json.loads(s.read_text())
    # the thesis's global optimum for gamma = 10 is 32.23; it crosses four singular points
    assert r["cost"] == pytest.approx(32.23, rel=0.01)
    check_periodic_csv(c, r["cost"])
    assert 1 <= r["promising_classes"] < r["homotopy_classes"]
    assert r["certified"] is True and r["classes_deformed"] + r["classes_culled_by_bound"] == 30
    for o in r["locally_optimal"]:
        assert o["lower_bound"] <= o["cost"] * (1 + BOUND_TOL)


def test_max_routes_opts_out_of_the_certificate(tmp_path):
    s = tmp_path / "g.json"
    rc, _, err = run_plan("global", TASKS / "crank_3r_gamma2.yaml", "--max-routes", "2", "--summary", s)
    assert rc == 0, err
    r = json.loads(s.read_text())
    # 2 of the 5 cyclic routes considered: the other 3 have no bound, so nothing is proven
    assert r["certified"] is False and r["classes_unresolved"] == 3
    assert r["best_bound_gap"] == pytest.approx(r["cost"], rel=1e-12)
    assert "global (not certified)" in r["initial"]["method"]


def test_all_classes_belongs_to_global():
    rc, _, err = run_plan("multistart", TASKS / "crank_3r_gamma2.yaml", "--all-classes")
    assert rc == 2 and "--all-classes goes with the global mode" in err


@pytest.mark.parametrize("task,classes,sequence", [
    # sec. 3.7.2: Tasks 1-3 (Figs. 3.4-3.7) and sec. 3.7.3, the 12-crossing task
    ("rik_3r_task1.yaml", 2, "R1^S1, R2^T2"),
    ("rik_3r_task2.yaml", 6, "R1^S1, R2^C2, R3^T1"),
    ("rik_3r_task3.yaml", 10, "R1^C1"),
    ("rik_3r_12crossings.yaml", 4556250,
     "R1^S1, R2^C2, R3^C1, R4^C2, R5^C1, R6^C2, R7^C1, R8^C2, R9^C1, R10^C2, R11^C1, R12^C2, R13^T1"),
])
def test_kinematic_3r_roadmap_counts_homotopy_classes(tmp_path, task, classes, sequence):
    s = tmp_path / "r.json"
    rc, _, err = run_plan("roadmap", TASKS / task, "--summary", s)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert r["sub_tasks"] == sequence
    assert r["homotopy_classes"] == classes
    assert r["coregular_radii"] == pytest.approx([0.2, 1 / 3, 0.4 + 1 / 3 - 4 / 15], abs=1e-12)


def test_kinematic_task_plans_without_compliance_columns(tmp_path):
    s, c = tmp_path / "s.json", tmp_path / "p.csv"
    rc, _, err = run_plan("multistart", TASKS / "rik_3r_12crossings.yaml", "--starts", "4", "--boundary", "free",
                          "--summary", s, "--csv", c)
    assert rc == 0, err
    header = open(c).readline().strip().split(",")
    assert header[:7] == ["t", "q_p1", "q_p2", "q_p3", "phi_p1", "phi_p2", "phi_p3"]
    r = json.loads(s.read_text())
    assert r["status"] == "completed"
    assert r["cost"] <= r["initial_cost_range"][0] + 1e-9  # deformation never makes the best seed worse
    assert max(float(x["task_error"]) for x in csv.DictReader(open(c))) < 1e-6


@pytest.mark.parametrize("mode", ["roadmap", "global"])
def test_infeasible_task_says_why(tmp_path, mode):
    s = tmp_path / "s.json"
    task = TASKS.parent / "tests" / "infeasible" / "crank_unrealizable.yaml"
    rc, _, err = run_plan(mode, task, "--summary", s)
    assert rc == 1, err
    r = json.loads(s.read_text())
    assert r["status"] == "infeasible"
    assert "no route" in r["reason"]
    assert r["routes"] == 0


def test_roadmap_nodes_from_the_boundary_edge_planner(tmp_path):
    # sec. 4.4: joint-limit nodes from boundary edges started at the S, T and C self-motions give
    # the same roadmap as the sweep
    s = tmp_path / "r.json"
    rc, _, err = run_plan("roadmap", TASKS / "crank_3r_gamma2.yaml", "--nodes", "boundary-edges", "--summary", s)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert r["node_source"] == "boundary_edges" and r["roadmap_status"] == "ok"
    assert (r["routes"], r["cyclic_routes"]) == (9, 5)
    rc, _, err = run_plan("roadmap", TASKS / "crank_3r_gamma2.yaml", "--nodes", "grid")
    assert rc == 2 and "--nodes: expected sweep, boundary-edges or traced" in err
