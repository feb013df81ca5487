#!/usr/bin/env python3
"""The side experiments of `make demo` (tools/demo_netns.sh), added to OUT/report.json:
gravity compensation, the wall push with planned and minimum compliance, the crank centre moved
5 mm, and the replay of the recorded run. Reads the simulator's state logs (OUT/<run>.csv), the
runtime's end lines (OUT/<run>.rt) and the planner's CSVs; usage: demo_experiments.py OUT ROOT."""
import csv
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import arm_file  # noqa: E402
import lcmlog  # noqa: E402


def rows(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def rt_line(path):
    """The end line of pcc-rt: its "key value" pairs, by name (the line grows fields)."""
    line = next((l for l in open(path) if l.startswith("pcc-rt: ticks ")), None)
    if line is None:
        raise SystemExit(f"demo_experiments: {path}: no pcc-rt summary line")
    words = line.split()[1:]
    pairs = dict(zip(words[::2], words[1::2]))
    try:
        return {"ticks": int(pairs["ticks"]), "state": pairs["state"], "plan_index": int(pairs["plan_index"]),
                "task_error": float(pairs["task_error"])}
    except (KeyError, ValueError):
        raise SystemExit(f"demo_experiments: {path}: malformed pcc-rt summary line: {line.strip()}") from None


def jacobian(lengths, q):
    """Position Jacobian of the planar chain (2 x n)."""
    n = len(lengths)
    th, pts = 0.0, [(0.0, 0.0)]
    for i in range(n):
        th += q[i]
        x, y = pts[-1]
        pts.append((x + lengths[i] * math.cos(th), y + lengths[i] * math.sin(th)))
    ex, ey = pts[-1]
    return [[-(ey - pts[i][1]) for i in range(n)], [ex - pts[i][0] for i in range(n)]]


def main():
    out, root = sys.argv[1], sys.argv[2]
    report_path = os.path.join(out, "report.json")
    report = json.load(open(report_path))
    n = 3
    # gravity: the block task's end, held 2 s, against its planned end
    block_plan = rows(os.path.join(out, "block_plan.csv"))
    x_end = (block_plan[-1]["x_1"], block_plan[-1]["x_2"])
    grav = {}
    for ff in ("dynamic", "none"):
        last = rows(os.path.join(out, f"block_gravity_{ff}.csv"))[-1]
        grav[ff] = math.hypot(last["x"] - x_end[0], last["y"] - x_end[1])
    report["gravity"] = {
        "task": "tasks/block_3r.yaml, vertical plane, final configuration held 3 s",
        "compensated_ee_err": grav["dynamic"],
        "uncompensated_ee_err": grav["none"],
    }
    # wall: the steady contact force with the reference 5 mm into the wall
    arm = arm_file.load(os.path.join(root, "arms/anthropomorphic_3r.yaml"))["arm"]
    lengths = [l["length"] for l in arm["links"]]
    qc_min = arm["vsa"]["compliance"][0]
    q_end = [block_plan[-1][f"q_p{i + 1}"] for i in range(n)]
    J = jacobian(lengths, q_end)
    c11_min = sum(J[0][i] ** 2 * qc_min for i in range(n))
    c11_planned = block_plan[-1]["x_3"]
    wall_text = open(os.path.join(root, "sim/env/block_end_wall.yaml")).read()
    wall_c = 1.0 / float(re.search(r"stiffness: *([0-9.e+]+)", wall_text).group(1))
    force = {}
    for name in ("wall_planned", "wall_min_compliance"):
        last = rows(os.path.join(out, f"{name}.csv"))[-1]
        force[name] = math.hypot(last["f_x"], last["f_y"])
    report["wall_push"] = {
        "commanded_position_error": 0.005,
        "direction": [1, 0],
        "force_planned_compliance": force["wall_planned"],
        "force_min_compliance": force["wall_min_compliance"],
        "force_ratio": force["wall_min_compliance"] / force["wall_planned"],
        "compliance_planned_c11": c11_planned,
        "compliance_min_c11": c11_min,
        "wall_compliance": wall_c,
        # the springs and the wall in series: the force is d / (C11 + 1 / k_wall)
        "compliance_ratio": (c11_planned + wall_c) / (c11_min + wall_c),
        "force_planned_expected": 0.005 / (c11_planned + wall_c),
        "force_min_compliance_expected": 0.005 / (c11_min + wall_c),
    }
    # crank centre 5 mm off: the runtime's own task error and the branch of the path
    nominal = rows(os.path.join(out, "crank.csv"))
    moved = rows(os.path.join(out, "crank_offset.csv"))
    k = min(len(nominal), len(moved))
    dq = max(abs(moved[j][f"q_p{i + 1}"] - nominal[j][f"q_p{i + 1}"]) for j in range(k) for i in range(n))
    same_elbow = all((moved[j]["q_p2"] > 0) == (nominal[j]["q_p2"] > 0) for j in range(k))
    radial = max(abs(math.hypot(r["x"] - 0.505, r["y"]) - 0.2) for r in moved[k // 10:])
    # the runtime's own task error |f(q_cmd) - x_ref - dx| per tick, once the offset has been
    # taken up (the SNS feedback, K = 200/s, needs ~0.1 s for 5 mm)
    status_t = lcmlog.load_types().rt_status_t  # of $PCC_BUILD_DIR (tools/demo.sh)
    task_err = [lcmlog.decode(status_t, ev.data).task_error
                for ev in lcmlog.read_log(os.path.join(out, "crank_offset.lcm")) if ev.channel == "PCC_RT_STATUS"][200:]
    report["crank_offset"] = {
        "offset": [0.005, 0.0],
        "rt_task_error_max_from_tick_200": max(task_err),
        "rt_final_task_error": rt_line(os.path.join(out, "crank_offset.rt"))["task_error"],
        "max_joint_deviation_from_nominal_run": dq,
        "same_elbow_branch": same_elbow,
        "max_distance_from_moved_circle": radial,
    }
    # replay: the recorded commands into a fresh simulator
    orig, rep = rows(os.path.join(out, "crank.csv"))[-1], rows(os.path.join(out, "crank_replay.csv"))[-1]
    keys = [f"q_p{i + 1}" for i in range(n)] + [f"phi_p{i + 1}" for i in range(n)] + [f"phi_c{i + 1}" for i in range(n)] + ["x", "y"]
    report["replay"] = {"final_state_max_abs_diff": max(abs(orig[c] - rep[c]) for c in keys)}
    tmp = report_path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(report, f, indent=2)
    os.replace(tmp, report_path)
    print(json.dumps({k: report[k] for k in ("gravity", "wall_push", "crank_offset", "replay")}, indent=2))


if __name__ == "__main__":
    main()
