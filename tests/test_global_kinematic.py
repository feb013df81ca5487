"""Global planning for kinematic-only 3R tasks with closed self-motion manifolds (thesis ch. 3):
the bifurcation-branch algorithm against the multi-start baseline of sec. 3.7.3."""
import csv

import pytest

from conftest import recomputed_cost


def test_task2_global_is_no_worse_than_multistart(plan):
    rc, s, c, err = plan("global", "rik_3r_task2.yaml", "--compare-starts", "16")
    assert rc == 0, err
    assert s["status"] == "completed"
    assert s["sequence"] == "R1^S1, R2^C2, R3^T1"
    assert s["homotopy_classes"] == s["homotopy_classes_by_3_4"] == s["routes"] == 6
    assert 1 <= s["promising_classes"] <= 6
    assert s["certified"] is True and s["best_bound_gap"] == 0
    assert s["classes_deformed"] + s["classes_culled_by_bound"] == 6 and s["classes_culled_by_bound"] >= 1
    assert s["deformed_classes"] == len(s["locally_optimal"]) + len(s["failed_classes"])
    costs = [o["cost"] for o in s["locally_optimal"]]
    assert min(costs) == s["cost"]
    for o in s["locally_optimal"]:
        assert o["lower_bound"] <= o["cost"] * (1 + 1e-9)
    best = min(s["locally_optimal"], key=lambda o: o["cost"])
    assert best["route"] == s["best_route"] == best["class_found"]
    ms = s["multistart"]
    assert ms["starts"] == 16 and ms["cost"] > 0 and ms["wall_time_s"] > 0
    assert s["cost"] <= ms["cost"] * (1 + 1e-6)
    assert s["global_wall_time_s"] > 0
    rows = list(csv.DictReader(open(c)))
    assert max(float(r["task_error"]) for r in rows) < 1e-6
    cost, t = recomputed_cost(c, 3, kinds=("p",))
    assert t[0] == 0.0 and t[-1] == 1.0
    assert cost == pytest.approx(s["cost"], rel=2e-3)


def test_task3_certified_equals_the_exhaustive_best(plan):
    # one sub-task of 10 classes: the bounds cull most of them, and deforming all of them
    # (--all-classes) finds nothing better
    rc, s, _, err = plan("global", "rik_3r_task3.yaml")
    assert rc == 0, err
    assert s["certified"] is True and s["classes_deformed"] + s["classes_culled_by_bound"] == 10
    assert s["classes_culled_by_bound"] >= 5
    rc, a, _, err = plan("global", "rik_3r_task3.yaml", "--all-classes")
    assert rc == 0, err
    assert a["classes_deformed"] == 10 and a["classes_culled_by_bound"] == 0
    assert s["cost"] == pytest.approx(a["cost"], rel=1e-9)
    for o in a["locally_optimal"]:
        assert o["cost"] >= s["cost"] * (1 - 1e-9)


def test_compare_starts_belongs_to_global(plan):
    rc, s, _, err = plan("multistart", "rik_3r_task2.yaml", "--compare-starts", "4")
    assert rc == 2 and "--compare-starts goes with the global mode" in err


def test_12_crossings_limited_run_is_not_certified(plan):
    # sec. 3.7.3: 4,556,250 classes; every sub-task class has an optimum, and the first upper
    # bound leaves fewer than 1 % of the classes promising (the thesis: 5,626). --max-routes 2
    # stops after the two cheapest joined seeds: not certified, and the gap says by how much
    rc, s, c, err = plan("global", "rik_3r_12crossings.yaml", "--max-routes", "2")
    assert rc == 0, err
    assert s["sequence"].startswith("R1^S1, R2^C2, R3^C1") and s["sequence"].endswith("R13^T1")
    assert s["homotopy_classes"] == s["homotopy_classes_by_3_4"] == 4556250
    assert s["subtask_optima"] == s["subtask_classes"] == 2 * 2 + 6 * 6 + 5 * 10
    assert 0 < s["promising_classes"] <= s["bound_candidates"] < 4556250 // 100
    assert s["deformed_classes"] == 2 and s["certified"] is False
    assert 0 < s["best_bound_gap"] <= s["cost"] and s["classes_unresolved"] == s["promising_classes"] - 2
    for o in s["locally_optimal"]:
        assert o["lower_bound"] <= o["cost"] * (1 + 1e-9)
    rows = list(csv.DictReader(open(c)))
    assert max(float(r["task_error"]) for r in rows) < 1e-6
    cost, _ = recomputed_cost(c, 3, kinds=("p",))
    assert cost == pytest.approx(s["cost"], rel=2e-3)


def test_12_crossings_certified_global_optimum(plan):
    # run to the end: every class deformed or culled by its bound (sub-task and pair optima), the
    # best 9.4561667 of sec. 3.7.3's spline (docs/global_planning.md); the time budget is make bench's
    rc, s, c, err = plan("global", "rik_3r_12crossings.yaml")
    assert rc == 0, err
    assert s["certified"] is True and s["best_bound_gap"] == 0 and s["classes_unresolved"] == 0
    assert s["classes_deformed"] + s["classes_culled_by_bound"] == 4556250
    assert s["classes_deformed"] == s["promising_classes"] < 1000
    assert s["cost"] == pytest.approx(9.4561667, rel=1e-6)
    assert s["best_route"] == "a|0|0|0|0|-1|0|+1|0|0|+1|-1"
    assert s["pair_optima"] > 0 and s["phase_wall_time_s"]["pairs"] > 0
    for o in s["locally_optimal"]:
        assert o["cost"] >= s["cost"]
        if o["route"] == o["class_found"]:
            assert o["lower_bound"] <= o["cost"] * (1 + 1e-9)
    assert "global (certified)" in s["initial"]["method"]


def test_all_classes_is_refused_on_millions_of_classes(plan):
    rc, s, c, err = plan("global", "rik_3r_12crossings.yaml", "--all-classes")
    assert rc == 2
    assert "--all-classes: the task has 4556250 homotopy classes, expected at most 100000" in err
