"""pcc-plan optimize: path optimization in null-space coordinates for any degree of redundancy
k = n - m >= 1 (docs/global_planning.md)."""
import csv
import json

import numpy as np
import pytest

from conftest import TASKS, recomputed_cost, run_plan

# task error of every CSV sample (the planner's own |f(q) - x(t)|, and the end-effector position
# recomputed here from the joint angles)
TASK_TOL = 1e-9


def check_csv(path, n, q_min, q_max, cost, lengths=None):
    rows = list(csv.DictReader(open(path)))
    t = np.array([float(r["t"]) for r in rows])
    assert t[0] == 0.0 and t[-1] == 1.0 and np.all(np.diff(t) > 0)
    assert max(float(r["task_error"]) for r in rows) <= TASK_TOL
    for r in rows:
        q = np.array([float(r[f"q_{k}{i}"]) for k in "pc" for i in range(1, n + 1)])
        assert np.all(q >= np.array(q_min) - 1e-9) and np.all(q <= np.array(q_max) + 1e-9), r["t"]
        qp = q[:n]
        lengths = LENGTHS[n] if lengths is None else np.asarray(lengths)
        a = np.cumsum(qp)
        pos = np.array([np.sum(lengths * np.cos(a)), np.sum(lengths * np.sin(a))])
        assert np.linalg.norm(pos - [float(r["x_1"]), float(r["x_2"])]) <= TASK_TOL, r["t"]
    if cost is not None:
        recomputed, _ = recomputed_cost(path, n)
        assert recomputed == pytest.approx(cost, rel=5e-3)
    return rows


LENGTHS = {4: np.array([0.4, 0.3, 0.2, 0.1]), 5: np.array([0.4, 0.3, 0.15, 0.1, 0.05])}
INF = float("inf")


def instantaneous_cost(tmp_path, task):
    s = tmp_path / "inst.json"
    rc, _, err = run_plan("instantaneous", TASKS / task, "--summary", s)
    assert rc == 0, err
    return json.loads(s.read_text())["cost"]


def test_5r_general_optimized_below_2_40(tmp_path):
    s, c, out = tmp_path / "o.json", tmp_path / "o.csv", tmp_path / "o.lcm"
    rc, _, err = run_plan("optimize", TASKS / "planar_5r_general.yaml", "--starts", "4", "--summary", s,
                          "--csv", c, "--out", out)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert r["mode"] == "optimize" and r["status"] == "completed"
    assert r["dor"] == 1 and r["starts"] == 4 and "SLSQP" in r["method"]
    # instantaneous 4.947; the 16-start multistart of the self-motion deformation finds 2.398
    assert r["cost"] <= 2.40
    assert instantaneous_cost(tmp_path, "planar_5r_general.yaml") == pytest.approx(4.947, abs=1e-3)
    optima = r["local_optima"]
    assert optima[0]["cost"] == r["cost"] and [o["cost"] for o in optima] == sorted(o["cost"] for o in optima)
    assert sum(o["starts"] for o in optima) <= 4
    # the plan's knot interpolant on the task within its budget (1e-9 m, 1e-8 relative compliance)
    interp = r["plan"]["interpolation"]
    assert r["max_task_error"] <= TASK_TOL and interp["position"] <= 1e-9 and interp["compliance"] <= 1e-8
    check_csv(c, 5, [-INF] * 5 + [0.001] * 5, [INF] * 5 + [10.0] * 5, r["cost"])
    assert out.stat().st_size > 0


def test_4r_particle_optimized_below_instantaneous(tmp_path):
    s, c = tmp_path / "o.json", tmp_path / "o.csv"
    rc, _, err = run_plan("optimize", TASKS / "planar_4r_particle_optimize.yaml", "--starts", "8", "--summary", s,
                          "--csv", c)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert r["dor"] == 3 and r["status"] == "completed"
    inst = instantaneous_cost(tmp_path, "planar_4r_particle_optimize.yaml")
    assert r["cost"] < 0.9 * inst
    assert r["max_task_error"] <= TASK_TOL
    check_csv(c, 4, [-np.pi, -2.8, -2.8, -2.8] + [0.001] * 4, [np.pi, 2.8, 2.8, 2.8] + [10.0] * 4, r["cost"])


def test_4r_particle_joint_criterion_below_instantaneous(tmp_path):
    """tasks/planar_4r_particle.yaml (k = 3, W = I, infinite joint limits): the criterion's cost
    (4.19) below the instantaneous path's (0.133), the optima ranked by it."""
    s, c, i = tmp_path / "o.json", tmp_path / "o.csv", tmp_path / "i.json"
    task = TASKS / "planar_4r_particle.yaml"
    rc, _, err = run_plan("optimize", task, "--starts", "8", "--summary", s, "--csv", c)
    assert rc == 0, err
    rc, _, err = run_plan("instantaneous", task, "--summary", i)
    assert rc == 0, err
    r, inst = json.loads(s.read_text()), json.loads(i.read_text())
    assert r["dor"] == 3 and r["criterion"] == "joint"
    assert inst["criterion_cost"] == pytest.approx(0.13288, abs=1e-5)
    assert r["criterion_cost"] < 0.5 * inst["criterion_cost"]
    costs = [o["cost"] for o in r["local_optima"]]
    assert costs[0] == r["criterion_cost"] and costs == sorted(costs)
    # (the actuator cost is not recomputed: q_c1 and q_c2 run down to their limit 0.001, where the exponential
    # profile's phi_c moves fast, makes finite differences of phi 1.5 % off the analytic rate)
    rows = check_csv(c, 4, [-INF] * 4 + [0.001] * 4, [INF] * 4 + [10.0] * 4, None, lengths=r["arm"]["link_length"])
    # W = I: the criterion's cost is the integral of 1/2 |dq/dt|^2, recomputed from the CSV
    t = np.array([float(x["t"]) for x in rows])
    q = np.array([[float(x[f"q_{k}{j}"]) for k in "pc" for j in range(1, 5)] for x in rows])
    dq = np.diff(q, axis=0) / np.diff(t)[:, None]
    assert float(np.sum(0.5 * np.sum(dq ** 2, axis=1) * np.diff(t))) == pytest.approx(r["criterion_cost"], rel=5e-3)


def test_4r_particle_fixed_ends(tmp_path):
    """One start (the task's q0): a fixed boundary keeps the instantaneous path's end configurations."""
    s, c, i = tmp_path / "o.json", tmp_path / "o.csv", tmp_path / "i.json"
    task = TASKS / "planar_4r_particle_optimize.yaml"
    rc, _, err = run_plan("optimize", task, "--starts", "1", "--boundary", "fixed", "--summary", s, "--csv", c)
    assert rc == 0, err
    rc, _, err = run_plan("instantaneous", task, "--summary", i)
    assert rc == 0, err
    r, inst = json.loads(s.read_text()), json.loads(i.read_text())
    assert r["boundary"] == "fixed"
    assert r["cost"] < inst["cost"]
    assert np.allclose(r["q0"], inst["q0"], atol=1e-9) and np.allclose(r["q1"], inst["q1"], atol=1e-9)
    check_csv(c, 4, [-np.pi, -2.8, -2.8, -2.8] + [0.001] * 4, [np.pi, 2.8, 2.8, 2.8] + [10.0] * 4, r["cost"])


def test_crank_periodic_reaches_the_global_optimum(tmp_path):
    """The closed crank task (3R-VSA, k = 1, periodic): the thesis's global optimum 7.90 (ERRATA 7)."""
    s, c = tmp_path / "o.json", tmp_path / "o.csv"
    rc, _, err = run_plan("optimize", TASKS / "crank_3r_gamma2.yaml", "--starts", "8", "--summary", s, "--csv", c)
    assert rc == 0, err
    r = json.loads(s.read_text())
    assert r["boundary"] == "periodic" and r["dor"] == 1
    assert r["cost"] == pytest.approx(7.90, rel=0.01)
    assert r["max_task_error"] <= TASK_TOL
    rows = list(csv.DictReader(open(c)))
    assert max(float(x["task_error"]) for x in rows) <= TASK_TOL
    q0 = np.array([float(rows[0][f"q_p{i}"]) for i in (1, 2, 3)])
    q1 = np.array([float(rows[-1][f"q_p{i}"]) for i in (1, 2, 3)])
    assert np.allclose(np.remainder(q1 - q0 + np.pi, 2 * np.pi) - np.pi, 0.0, atol=1e-9)
    for x in rows:
        for i in (1, 2, 3):
            assert 0.001 <= float(x[f"q_c{i}"]) <= 10.0


def test_optimize_without_redundancy_is_bad_input(tmp_path):
    task = tmp_path / "two_link.yaml"
    task.write_text("""name: two_link
arm:
  links: [{length: 0.5}, {length: 0.4}]
task:
  coordinates: particle-kinematic
  path: {kind: linear, start: {position: [0.6, 0.2]}, end: {position: [0.5, 0.4]}}
initial: {q0: [10, 60], units: deg}
""")
    s = tmp_path / "s.json"
    rc, out, err = run_plan("optimize", task, "--summary", s)
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and "n - m >= 1, got n - m = 0" in err
    assert not s.exists()
    # k < 0: one VSA link on a particle task (n = 2, m = 5)
    task.write_text("""name: one_link
arm:
  links: [{length: 0.5}]
  vsa: {profile: exponential, phi: [0, pi/2], compliance: [0.001, 10]}
task:
  coordinates: particle
  path: {kind: linear, start: {position: [0.5, 0.0], compliance: [0.1, 0.1]},
         end: {position: [0.4, 0.3], compliance: [0.1, 0.1]}}
initial: {q0: [0, 1], units: rad}
""")
    rc, out, err = run_plan("optimize", task, "--summary", s, "--csv", tmp_path / "p.csv")
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and "n - m >= 1, got n - m = -3" in err
    assert list(tmp_path.iterdir()) == [task]


# --- obstacles: tasks/obstacle_4r.yaml, the 4R task above with a block where its free optimum's
# second and third joints pass ---

def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _point_segment(p, a, b):
    ab, ap = np.subtract(b, a), np.subtract(p, a)
    s = min(1.0, max(0.0, float(np.dot(ap, ab) / np.dot(ab, ab))))
    return float(np.linalg.norm(ap - s * ab))


def segment_polygon_distance(a, b, poly):
    """Exact distance from segment ab to a convex counterclockwise polygon (0 if they meet),
    written here independently of the planner's CGAL code."""
    inside = all(_cross(poly[i], poly[(i + 1) % len(poly)], a) >= 0 for i in range(len(poly)))
    if inside:
        return 0.0
    d = float("inf")
    for i in range(len(poly)):
        c, e = poly[i], poly[(i + 1) % len(poly)]
        d1, d2 = _cross(a, b, c), _cross(a, b, e)
        d3, d4 = _cross(c, e, a), _cross(c, e, b)
        if d1 * d2 < 0 and d3 * d4 < 0:
            return 0.0
        d = min(d, _point_segment(a, c, e), _point_segment(b, c, e), _point_segment(c, a, b), _point_segment(e, a, b))
    return d


def smallest_link_distance(rows, lengths, poly):
    """Per CSV sample the smallest distance of any link to the polygon."""
    out = []
    for r in rows:
        p, th, dmin = np.zeros(2), 0.0, float("inf")
        for i, length in enumerate(lengths, start=1):
            th += float(r[f"q_p{i}"])
            e = p + length * np.array([np.cos(th), np.sin(th)])
            dmin = min(dmin, segment_polygon_distance(p, e, poly))
            p = e
        out.append(dmin)
    return np.array(out)


@pytest.fixture(scope="module")
def obstacle_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("obstacle_4r")
    runs = {}
    for name, extra in (("obstacle", []), ("free", ["--env", "none"])):
        s, c = d / f"{name}.json", d / f"{name}.csv"
        rc, _, err = run_plan("optimize", TASKS / "obstacle_4r.yaml", "--starts", "8", "--summary", s, "--csv", c,
                              *extra)
        assert rc == 0, err
        runs[name] = json.loads(s.read_text()), list(csv.DictReader(open(c))), c
    return runs


BLOCK = [(0.2, -0.3), (0.3, -0.3), (0.3, -0.2), (0.2, -0.2)]  # sim/env/obstacle_4r.yaml
BLOCK_CLEARANCE = 0.02


def test_optimum_keeps_the_clearance_at_every_sample(obstacle_runs):
    s, rows, path = obstacle_runs["obstacle"]
    assert s["status"] == "completed" and s["environment"]["path_checked"]
    assert s["environment"]["obstacles"][0]["polygon"] == [list(v) for v in BLOCK]
    d = smallest_link_distance(rows, s["arm"]["link_length"], BLOCK)
    assert d.min() >= BLOCK_CLEARANCE - 1e-9
    # the clearance is active: the optimum touches it
    assert d.min() <= BLOCK_CLEARANCE + 1e-6
    check_csv(path, 4, [-np.pi, -2.8, -2.8, -2.8] + [0.001] * 4, [np.pi, 2.8, 2.8, 2.8] + [10.0] * 4, s["cost"])


def test_free_optimum_crosses_the_block_and_costs_less(obstacle_runs):
    s_obs = obstacle_runs["obstacle"][0]
    s_free, rows_free, _ = obstacle_runs["free"]
    assert "environment" not in s_free
    d = smallest_link_distance(rows_free, s_free["arm"]["link_length"], BLOCK)
    assert d.min() == 0.0, "the unconstrained optimum passes through the block"
    # the free optimum is that of tasks/planar_4r_particle_optimize.yaml (0.5966); the block costs
    assert s_free["cost"] == pytest.approx(0.5966, abs=1e-3)
    assert s_obs["cost"] > 1.2 * s_free["cost"]
    seeds = s_obs["failed_seeds"]
    assert all("obstacle 'block'" in f["reason"] for f in seeds if f["reason"].startswith("instantaneous seed"))


def test_multistart_refuses_obstacles(tmp_path):
    s = tmp_path / "s.json"
    rc, _, err = run_plan("multistart", TASKS / "obstacle_4r.yaml", "--summary", s)
    assert rc == 2
    assert len(err.strip().splitlines()) == 1
    assert "obstacles are kept clear by modes instantaneous and optimize, got multistart" in err
    assert not s.exists()
