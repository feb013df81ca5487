#!/usr/bin/env python3
"""Report on a recorded run of pcc-rt and pcc-sim: timing, tracking against the plan, compliance
probes against the plan, command limits and, from a second log, the hold after a link loss.

usage: demo_report.py [DIR] --log RUN.lcm --plan PLAN.lcm --arm ARM.yaml [--link-loss-log LOSS.lcm]
                      [--turns N] --out-dir OUT
With DIR, the inputs default to DIR/run.lcm, DIR/plan.lcm, DIR/arm.yaml, DIR/link_loss.lcm (if it
exists) and the output to DIR. The plan at each tick is the one the runtime plays (pcc-rt
--plan-samples of the build directory). Writes OUT/report.json and OUT/ee_path.png,
OUT/actuator_cmd.png, OUT/timing.png, each through a temporary file and a rename; report.json
last. Definitions of the keys: docs/demo_report.md.
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import arm_file  # noqa: E402
import lcmlog  # noqa: E402

# channel -> type of the generated package pcc
CHANNELS = {
    "PCC_ACTUATOR_CMD": "actuator_cmd_t",
    "PCC_RT_STATUS": "rt_status_t",
    "PCC_JOINT_STATE": "joint_state_t",
    "PCC_SIM_CONTACT": "sim_contact_t",
    "PCC_PROBE_RESULT": "probe_result_t",
    "PCC_TASK_OFFSET": "task_offset_t",
}
# pcc_sup_reason_t (firmware/rt/pcc_supervisor.h)
REASONS = {0: "none", 1: "stale", 2: "bad_frame", 3: "tick", 4: "hold_timeout", 5: "plan_dry"}
PLOTS = ("ee_path.png", "actuator_cmd.png", "timing.png")


class ReportError(Exception):
    """Bad input; str() is one line."""


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        print(f"demo_report: {message} (see --help)", file=sys.stderr)
        sys.exit(2)


def worst(values):
    """The largest value, NaN if any is NaN (max() would depend on the order), None if empty."""
    values = list(values)
    if not values:
        return None
    return math.nan if any(math.isnan(v) for v in values) else max(values)


def finite_or_text(v):
    """JSON has no NaN or infinity: such values are written as the strings nan, inf, -inf."""
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)
    if isinstance(v, dict):
        return {k: finite_or_text(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [finite_or_text(x) for x in v]
    return v


def percentile(values, p):
    """Nearest rank: the smallest sample with at least a fraction p of the samples at or below it
    (as pcc-rt's own p99). None without samples."""
    if not values:
        return None
    s = sorted(values)
    return s[max(1, math.ceil(p * len(s))) - 1]


def load_arm(path):
    """(name, n_p, primary range, VSA range) of an arm file (docs/arm_format.md)."""
    try:
        doc = arm_file.load(path)
        arm = doc["arm"]
        n_p = len(arm["links"])
        vsa = [float(v) for v in arm["vsa"]["phi"]]
        primary = [float(v) for v in arm_file.runtime(doc)["actuator"]["primary"]]
    except OSError as e:
        raise ReportError(f"{path}: cannot read ({e.strerror})") from None
    except UnicodeDecodeError:
        raise ReportError(f"{path}: not YAML (not UTF-8 text)") from None
    except arm_file.ArmFileError as e:
        raise ReportError(str(e)) from None
    except (KeyError, TypeError, ValueError) as e:
        raise ReportError(f"{path}: missing or malformed {e} (arm.links, arm.vsa.phi and "
                          "runtime.actuator.primary)") from None
    if n_p < 1 or len(vsa) != 2 or len(primary) != 2 or not vsa[0] < vsa[1] or not primary[0] < primary[1]:
        raise ReportError(f"{path}: expected arm.links and increasing pairs arm.vsa.phi and runtime.actuator.primary")
    return str(arm.get("name", "arm")), n_p, primary, vsa


def read_run_log(path, pcc):
    """(events in log order as (channel, event, message), counts per channel)."""
    try:
        events = lcmlog.read_log(path)
        decoded, other = lcmlog.decode_events(events, {ch: getattr(pcc, t) for ch, t in CHANNELS.items()})
    except lcmlog.LcmLogError as e:
        raise ReportError(str(e) if str(e).startswith(str(path)) else f"{path}: {e}") from None
    order = []
    for ch, items in decoded.items():
        order += [(ev.offset, ch, ev, msg) for ev, msg in items]
    order.sort(key=lambda r: r[0])
    counts = {ch: len(items) for ch, items in decoded.items() if items}
    counts.update(other)
    return [(ch, ev, msg) for _, ch, ev, msg in order], counts


def target_index(status, last, run_state):
    """The plan tick whose q the tick's command targets: a RUN tick using plan tick k steps q_cmd
    to plan tick k + 1 (docs/runtime.md, one tick); INIT, HOLD and FAULT keep the reached one."""
    k = status.plan_index
    return k + 1 if status.state == run_state and k < last else k


def compliance_matrix(x_c, m_p):
    """The symmetric C_x from its upper triangle, row by row (docs/conventions.md)."""
    C = [[0.0] * m_p for _ in range(m_p)]
    it = iter(x_c)
    for r in range(m_p):
        for c in range(r, m_p):
            C[r][c] = C[c][r] = next(it)
    return C


def position_block(C, m):
    """The upper triangle of C's top-left m x m block, row by row."""
    return [C[r][c] for r in range(m) for c in range(r, m)]


def rel_err(est, ref):
    """|est - ref| / |ref| over the upper triangle, as pcc-sim's probe_result.error_rel."""
    den = math.sqrt(sum(r * r for r in ref))
    return math.sqrt(sum((e - r) ** 2 for e, r in zip(est, ref))) / den if den > 0 else None


def second_difference_max(series):
    """Largest |v[k+1] - 2 v[k] + v[k-1]| over (tick, values) entries of three consecutive ticks,
    finite values only: {"value", "tick" (k), "index"}, or None."""
    best = None
    by_tick = dict(series)
    for k, v in series:
        a, b = by_tick.get(k - 1), by_tick.get(k + 1)
        if a is None or b is None:
            continue
        for i, (x0, x1, x2) in enumerate(zip(a, v, b)):
            d = x2 - 2.0 * x1 + x0
            if math.isfinite(d) and (best is None or abs(d) > best["value"]):
                best = {"value": abs(d), "tick": k, "index": i}
    return best


def analyse_run(events, counts, header, samples, arm, status_t):
    name, n_p, primary, vsa = arm
    n_q, m_p = header.n_q, header.m_p
    last = len(samples) - 1
    run_state = status_t.STATE_RUN
    statuses = [m for ch, _, m in events if ch == "PCC_RT_STATUS"]
    if not statuses:
        raise ReportError("run log: no PCC_RT_STATUS message")
    ticks = [s.tick for s in statuses]
    for a, b in zip(ticks, ticks[1:]):
        if b <= a:
            raise ReportError(f"run log: rt_status tick {b} after {a} (more than one run in the log?)")
    by_tick = {s.tick: s for s in statuses}
    rep = {"channels": counts, "ticks": len(statuses),
           "ticks_missing": ticks[-1] - ticks[0] + 1 - len(by_tick)}

    # timing: every status but tick 0's, which reports no previous tick
    timed = [s for s in statuses if s.tick != 0]
    compute = [s.compute_us for s in timed]
    late = [s.late_us for s in timed]
    rep.update({
        "timing_samples": len(timed),
        "deadline_misses": statuses[-1].deadline_misses,
        "late_wakeups_p99_us": percentile(late, 0.99),
        "late_us_max": worst(late),
        "compute_us_median": percentile(compute, 0.5),
        "compute_us_p99": percentile(compute, 0.99),
        "compute_us_max": worst(compute),
        # SNS task scaling: ticks whose task the rate and joint limits did not admit in full
        "scaled_ticks": statuses[-1].scaled_ticks,
        "task_scale_min": min(s.task_scale for s in statuses),
        # the commanded path against the plan's task reference, while it plays
        "rt_task_error_max": max((s.task_error for s in statuses if s.state == run_state), default=None),
    })

    # commands against the actuator limits, and their reference against the targeted plan sample
    lo = [primary[0]] * n_p + [vsa[0]] * n_p
    hi = [primary[1]] * n_p + [vsa[1]] * n_p
    out_of_range, ref_err, cmds = 0, 0.0, []
    for ch, ev, m in events:
        if ch != "PCC_ACTUATOR_CMD":
            continue
        cmds.append(m)
        phi = m.phi[:2 * n_p]
        if m.n_q != 2 * n_p or not all(math.isfinite(v) and a <= v <= b for v, a, b in zip(phi, lo, hi)):
            out_of_range += 1
        st = by_tick.get(m.tick)
        if st is not None and m.n_q == n_q:
            q = samples[target_index(st, last, run_state)].q
            ref_err = max(ref_err, max(abs(a - b) for a, b in zip(m.q_ref[:n_q], q[:n_q])))
    rep.update({"commands": len(cmds), "commands_out_of_range": out_of_range,
                "command_ref_vs_plan_q_max": ref_err if cmds else None,
                "task_offsets": counts.get("PCC_TASK_OFFSET", 0),
                "command_phi_d2_max": second_difference_max([(m.tick, m.phi[:2 * n_p]) for m in cmds]),
                "plan_phi_d2_max": second_difference_max([(k, s.phi[:n_q]) for k, s in enumerate(samples)])})

    # end effector and probes against the plan sample targeted by the command in force: the
    # latest command before the message in the log's order
    cmd = None
    before, unmatched, errs, path, probes = 0, 0, [], [], []
    last_p, contact_tick = None, None
    for ch, ev, m in events:
        if ch == "PCC_ACTUATOR_CMD":
            cmd = m
            continue
        if ch not in ("PCC_SIM_CONTACT", "PCC_PROBE_RESULT"):
            continue
        st = by_tick.get(cmd.tick) if cmd is not None else None
        in_force = cmd is not None
        if ch == "PCC_SIM_CONTACT":
            contact_tick = m.cmd_tick
        if contact_tick is not None:
            # the simulator names the command in force (a probe: that of the contact published
            # just before it, the same period): exact, whatever the two clocks did
            in_force = contact_tick >= 0
            st = by_tick.get(contact_tick) if in_force else None
        k = target_index(st, last, run_state) if st is not None else None
        if ch == "PCC_SIM_CONTACT":
            last_p = m.p
            path.append((m.p, k))
            if not in_force:
                before += 1
            elif st is None:
                unmatched += 1
            else:
                x = samples[k].x
                errs.append(math.hypot(m.p[0] - x[0], m.p[1] - x[1]))
            continue
        mp = m.m_p
        c_x = m.c_x[:mp * (mp + 1) // 2]
        pr = {"utime": m.utime, "tick": contact_tick if contact_tick is not None else cmd.tick if cmd else None,
              "plan_index": k, "c_x": c_x,
              "c_x_plan": None, "rel_err": None, "rel_err_sim": m.error_rel, "p": last_p}
        if k is not None:
            C = compliance_matrix(samples[k].x[m_p:header.m_x], m_p)
            pr["c_x_plan"] = position_block(C, min(mp, m_p))
            pr["rel_err"] = rel_err(c_x, pr["c_x_plan"])
        probes.append(pr)
    rep.update({
        "ee_contacts": len(path),
        "ee_contacts_compared": len(errs),
        "ee_contacts_before_first_command": before,
        "ee_contacts_without_status": unmatched,
        "max_ee_pos_err": worst(errs),
        "ee_pos_err_rms": math.sqrt(sum(e * e for e in errs) / len(errs)) if errs else None,
        "compliance_probes": len(probes),
        "compliance_probe_rel_err": worst(p["rel_err"] for p in probes if p["rel_err"] is not None),
        "compliance_probe_rel_err_sim": worst(p["rel_err_sim"] for p in probes),
        "compliance_probes_without_plan_sample": sum(p["rel_err"] is None for p in probes),
        "probes": probes,
    })

    js = [m for ch, _, m in events if ch == "PCC_JOINT_STATE"]
    st = statuses[-1]
    rep["final_state"] = {
        "runtime": state_name(status_t, st.state), "tick": st.tick, "plan_index": st.plan_index,
        "reason": REASONS.get(st.reason, str(st.reason)),
        "plant_q": js[-1].q[:js[-1].n_q] if js else None,
        "plant_ee": last_p,
    }
    return rep, {"path": path, "cmds": cmds, "compute": compute, "late": late, "probes": probes}


def state_name(status_t, s):
    return lcmlog.state_names(status_t).get(s, str(s))


def analyse_link_loss(events, status_t):
    """Ticks from the runtime's taking of the last joint state to its first HOLD status."""
    hold = status_t.STATE_HOLD
    last_js = max((i for i, (ch, _, _) in enumerate(events) if ch == "PCC_JOINT_STATE"), default=None)
    if last_js is None:
        raise ReportError("link-loss log: no PCC_JOINT_STATE message")
    after = [m for ch, _, m in events[last_js + 1:] if ch == "PCC_RT_STATUS"]
    if not after:
        raise ReportError("link-loss log: no PCC_RT_STATUS after the last joint state")
    k_recv = after[0].tick
    first_hold = next((s for s in after if s.state == hold), None)
    cmds = [m for ch, _, m in events if ch == "PCC_ACTUATOR_CMD"]
    out = {"last_state_utime": events[last_js][2].utime, "last_state_tick": k_recv,
           "hold_tick": None, "stale_ticks_at_hold": None, "hold_reason": None,
           "final_state": state_name(status_t, after[-1].state), "final_tick": after[-1].tick,
           "hold_command_change_max": None}
    if first_hold is not None:
        out.update({"hold_tick": first_hold.tick, "stale_ticks_at_hold": first_hold.stale_ticks,
                    "hold_reason": REASONS.get(first_hold.reason, str(first_hold.reason))})
        # HOLD repeats the last safe command: every command from the first HOLD tick on
        held = [c for c in cmds if c.tick >= first_hold.tick]
        before = [c for c in cmds if c.tick < first_hold.tick]
        if held and before:
            ref = before[-1].phi
            out["hold_command_change_max"] = max(abs(a - b) for c in held for a, b in zip(c.phi, ref))
    ticks = first_hold.tick - k_recv if first_hold is not None else None
    return ticks, out


def plot_all(out_dir, header, samples, arm, data, tmp_paths):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.patches import Ellipse

    _, n_p, primary, vsa = arm
    m_p, m_x = header.m_p, header.m_x
    dt = header.dt_us * 1e-6

    def save(fig, name):
        tmp = os.path.join(out_dir, f".{name}.{os.getpid()}.tmp.png")
        tmp_paths.append((tmp, os.path.join(out_dir, name)))
        fig.tight_layout()
        fig.savefig(tmp, dpi=110)
        plt.close(fig)

    # planned and realized end-effector path with compliance ellipses
    fig, ax = plt.subplots(figsize=(7, 6))
    xs = np.array([s.x[:2] for s in samples])
    ax.plot(xs[:, 0], xs[:, 1], "k-", lw=1.5, label="planned x_p")
    if data["path"]:
        ps = np.array([p for p, _ in data["path"]])
        ax.plot(ps[:, 0], ps[:, 1], "-", color="tab:orange", lw=1, label="simulated end effector")
    probes = data["probes"]
    marks = [(p["plan_index"], p["c_x"], p["p"]) for p in probes if p["plan_index"] is not None]
    if not marks:  # no probe: the planned ellipses alone at six times
        marks = [(int(round(i * (len(samples) - 1) / 5)), None, None) for i in range(6)]
    planned = [compliance_matrix(samples[k].x[m_p:m_x], m_p) for k, _, _ in marks]
    biggest = max(max(np.linalg.eigvalsh(np.array(C)[:2, :2])) for C in planned)
    extent = max(np.ptp(xs[:, 0]), np.ptp(xs[:, 1]), 1e-3)
    scale = 0.08 * extent / biggest if biggest > 0 else 1.0

    def ellipse(C, centre, **kw):
        w, v = np.linalg.eigh(np.array(C)[:2, :2])
        ang = math.degrees(math.atan2(v[1, 1], v[0, 1]))
        return Ellipse(centre, 2 * scale * w[1], 2 * scale * w[0], angle=ang, fill=False, **kw)

    for i, ((k, c_x, p), C) in enumerate(zip(marks, planned)):
        ax.add_patch(ellipse(C, samples[k].x[:2], color="tab:blue", lw=1.2,
                             label="planned C_x (plan x_c)" if i == 0 else None))
        if c_x is not None and p is not None:
            ax.add_patch(ellipse(compliance_matrix(c_x, 2), p, color="tab:red", lw=1, ls="--",
                                 label="probed C_x" if i == 0 else None))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x / L")
    ax.set_ylabel("y / L")
    ax.set_title(f"end-effector path; ellipses: displacement under a force of {scale:.3g} f_g")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, "ee_path.png")

    # actuator commands
    fig, axs = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    cmds = data["cmds"]
    t = np.array([c.utime for c in cmds]) * 1e-6
    for j, (a, lim, label) in enumerate(((axs[0], primary, "phi_p"), (axs[1], vsa, "phi_c"))):
        for i in range(n_p):
            a.plot(t, [c.phi[j * n_p + i] for c in cmds], lw=1, label=f"{label}{i + 1}")
        for v in lim:
            a.axhline(v, color="k", ls=":", lw=0.8)
        a.set_ylabel(f"{label} (rad)")
        a.legend(loc="best", fontsize=8)
        a.grid(alpha=0.3)
    axs[0].set_title(f"actuator commands ({len(cmds)}); dotted: limits (plan period {dt * 1e3:g} ms)")
    axs[1].set_xlabel("runtime time (s)")
    save(fig, "actuator_cmd.png")

    # tick timing
    fig, axs = plt.subplots(1, 2, figsize=(9, 4))
    for a, vals, label in ((axs[0], data["compute"], "compute_us"), (axs[1], data["late"], "late_us")):
        if vals:
            a.hist(vals, bins=min(60, max(5, len(set(vals)))), color="tab:gray", log=True)
            a.set_title(f"{label}: median {percentile(vals, 0.5)}, p99 {percentile(vals, 0.99)}, "
                        f"max {max(vals)}", fontsize=9)
        a.set_xlabel(f"{label} (microseconds)")
        a.set_ylabel("ticks")
    save(fig, "timing.png")


def read_plan(args, pcc, arm):
    """(header, [PlanSample] per tick): the plan file's format checks and its arm here, so a bad
    file is named in lcmlog's words; then the ticks as pcc-rt plays them."""
    try:
        header, _ = lcmlog.read_plan(args.plan, pcc)
    except lcmlog.LcmLogError as e:
        raise ReportError(str(e)) from None
    plan_arm = lcmlog.c_string(header.arm_name)
    if plan_arm != arm[0] or header.n_joints != arm[1]:
        raise ReportError(f"{args.plan}: plan for arm '{plan_arm}' with {header.n_joints} joints, "
                          f"{args.arm} is '{arm[0]}' with {arm[1]}")
    try:
        samples = lcmlog.plan_samples(args.plan, args.arm, args.build, args.turns, header)
    except lcmlog.LcmLogError as e:
        raise ReportError(str(e)) from None
    return header, samples


def plan_summary(args, header):
    """The plan's dimensions, size and passes played (the report's key plan)."""
    return {"arm": lcmlog.c_string(header.arm_name), "n_q": header.n_q, "m_x": header.m_x,
            "dt_us": header.dt_us, "knot_count": header.knot_count, "bytes": os.path.getsize(args.plan),
            "periodic": bool(header.periodic), "turns": args.turns or header.turns}


def build_report(args):
    pcc = lcmlog.load_types(args.build)
    arm = load_arm(args.arm)
    header, samples = read_plan(args, pcc, arm)
    events, counts = read_run_log(args.log, pcc)
    report = {"inputs": {"log": args.log, "plan": args.plan, "arm": args.arm,
                         "link_loss_log": args.link_loss_log},
              "plan": plan_summary(args, header)}
    rep, data = analyse_run(events, counts, header, samples, arm, pcc.rt_status_t)
    report.update(rep)
    report["hold_ticks_after_link_loss"], report["link_loss"] = None, None
    if args.link_loss_log:
        loss, _ = read_run_log(args.link_loss_log, pcc)
        report["hold_ticks_after_link_loss"], report["link_loss"] = analyse_link_loss(loss, pcc.rt_status_t)
    return report, header, samples, arm, data


def main(argv=None):
    ap = Parser(description=__doc__.split("\n\n")[0],
                                 epilog="Keys: docs/demo_report.md")
    ap.add_argument("dir", nargs="?", help="directory with run.lcm, plan.lcm, arm.yaml [, link_loss.lcm]")
    ap.add_argument("--log", help="LCM log of the run (lcm-logger)")
    ap.add_argument("--plan", help="plan file the runtime played (pcc-plan --out)")
    ap.add_argument("--arm", help="the runtime's arm file (YAML, docs/arm_format.md)")
    ap.add_argument("--link-loss-log", help="LCM log of a run whose plant stopped mid-way")
    ap.add_argument("--turns", type=int, help="passes of a periodic plan the runtime played, if not "
                    "the plan's own (pcc-rt --turns)")
    ap.add_argument("--out-dir", help="directory for report.json and the plots")
    ap.add_argument("--build", help="build directory with the generated message types "
                    "(default: $PCC_BUILD_DIR, else build/)")
    ap.add_argument("--no-plots", action="store_true", help="report.json only")
    args = ap.parse_args(argv)
    if args.dir:
        d = args.dir
        args.log = args.log or os.path.join(d, "run.lcm")
        args.plan = args.plan or os.path.join(d, "plan.lcm")
        args.arm = args.arm or os.path.join(d, "arm.yaml")
        loss = os.path.join(d, "link_loss.lcm")
        args.link_loss_log = args.link_loss_log or (loss if os.path.exists(loss) else None)
        args.out_dir = args.out_dir or d
    tmp_paths = []
    try:
        for opt in ("log", "plan", "arm", "out_dir"):
            if not getattr(args, opt):
                raise ReportError(f"--{opt.replace('_', '-')}: required (or give DIR; see --help)")
        if not os.path.isdir(args.out_dir):
            raise ReportError(f"{args.out_dir}: not a directory")
        report, header, samples, arm, data = build_report(args)
        if not args.no_plots:
            plot_all(args.out_dir, header, samples, arm, data, tmp_paths)
        report["plots"] = [] if args.no_plots else list(PLOTS)
        text = json.dumps(finite_or_text(report), indent=1, allow_nan=False) + "\n"
        for tmp, final in tmp_paths:
            os.replace(tmp, final)
        tmp_paths = []
        lcmlog.write_atomic(os.path.join(args.out_dir, "report.json"), text.encode())
    except (ReportError, lcmlog.LcmLogError) as e:
        print(f"demo_report: {e}", file=sys.stderr)
        return 2
    except (OSError, ValueError) as e:
        print(f"demo_report: {e}", file=sys.stderr)
        return 2
    finally:
        for tmp, _ in tmp_paths:
            if os.path.exists(tmp):
                os.unlink(tmp)
    r = report
    print(f"demo_report: {r['ticks']} ticks, {r['deadline_misses']} deadline misses, compute p99 "
          f"{r['compute_us_p99']} us, max EE error {fmt(r['max_ee_pos_err'])}, probes {r['compliance_probes']} "
          f"(max rel. error vs plan {fmt(r['compliance_probe_rel_err'])}), "
          f"{r['commands_out_of_range']} commands out of range -> {args.out_dir}/report.json")
    return 0


def fmt(v):
    return "n/a" if v is None else f"{v:.3g}"


if __name__ == "__main__":
    sys.exit(main())
