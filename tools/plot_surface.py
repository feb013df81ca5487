#!/usr/bin/env python3
"""Draw the RIKC solution surface of a roadmap (like thesis Figs. 4.10b / 4.11b).

t across, psi up; colour from the three VSA positions (red, green, blue = phi_c1..3 scaled to
their ranges), white where no feasible configuration exists; coregular values (singular points)
as crosses, roadmap nodes as dots and edges along their regions. A roadmap traced without the 3R
chart (pcc-plan roadmap --nodes traced, any arm with one degree of redundancy) has no colour
grid: its slices are drawn as grey bars over the coordinate range of each admissible piece.
"""
import argparse
import json
import math
import os
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--roadmap", required=True, help="JSON written by pcc-plan roadmap --plot")
    ap.add_argument("--task", default="", help="task file (for the title)")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    try:
        with open(args.roadmap) as f:
            r = json.load(f)
    except (OSError, ValueError) as e:
        print(f"plot_surface: {e}", file=sys.stderr)
        sys.exit(2)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(12, 6.5))
    if "vsa_grid" in r:
        grid = r["vsa_grid"]
        gt, gp = len(grid), len(grid[0])
        img = np.ones((gp, gt, 3))
        for a, row in enumerate(grid):
            for b, c in enumerate(row):
                if c is not None:
                    img[b, a] = np.clip(c, 0.0, 1.0)
        ax.imshow(img, origin="lower", extent=[0, 1, -math.pi, math.pi], aspect="auto", interpolation="nearest")
    else:
        for s in r.get("slices_data", []):
            for lo, hi in s["intervals"]:  # lo in [-pi, pi), hi may pass pi: drawn in two bars then
                for a, b in ((lo, min(hi, math.pi)), (-math.pi, hi - 2 * math.pi)):
                    if b > a:
                        ax.plot([s["t"], s["t"]], [a, b], "-", color="0.75", lw=0.6, zorder=1)
        ax.set_xlim(0, 1)
        ends = [v for s in r.get("slices_data", []) for iv in s["intervals"] for v in iv]
        lo, hi = (min(ends), max(ends)) if ends else (-math.pi, math.pi)
        if hi - lo < 1.5 * math.pi and hi <= math.pi:  # the pieces' range, where it does not wrap
            pad = 0.05 * (hi - lo) + 1e-3
            ax.set_ylim(lo - pad, hi + pad)
        else:
            ax.set_ylim(-math.pi, math.pi)
    for e in r.get("roadmap_edges", []):
        cl = e["centreline"]
        if len(cl) > 1:
            t, p = zip(*cl)
            p = np.unwrap(np.array(p))
            ax.plot(t, (p + math.pi) % (2 * math.pi) - math.pi, ".", color="k", ms=1.5)
    kinds = {"start": ("o", "w"), "end": ("o", "w"), "split": ("s", "0.5"), "merge": ("s", "0.5"),
             "birth": ("^", "0.5"), "death": ("v", "0.5"), "singularity": ("D", "k")}
    for n in r.get("roadmap_nodes", []):
        m, col = kinds.get(n["kind"], ("o", "k"))
        psi = 0.5 * (n["psi"][0] + n["psi"][1])
        psi = (psi + math.pi) % (2 * math.pi) - math.pi
        ax.plot(n["t"], psi, m, mfc=col, mec="k", ms=6)
    for i, path in enumerate(r.get("paths", [])):
        if len(path) < 2:
            continue
        t, p = (np.array(v) for v in zip(*path))
        breaks = np.nonzero(np.abs(np.diff(p)) > math.pi)[0] + 1  # draw across the psi seam in pieces
        label = "best path" if i == 0 else ("other local optima" if i == 1 else None)
        for k, (a, b) in enumerate(zip(np.r_[0, breaks], np.r_[breaks, len(t)])):
            ax.plot(t[a:b], p[a:b], "-", color="red" if i == 0 else "0.25", lw=2.5 if i == 0 else 1.2,
                    label=label if k == 0 else None, zorder=5 if i == 0 else 4)
    if r.get("paths"):
        ax.legend(loc="upper right", fontsize=8)
    for c in r.get("coregular_values", []):
        ax.plot(c["t"], c["psi"], "x", color="red" if c["feasible"] else "0.6", ms=10, mew=2)
    name = r["task"]["name"]
    elbow = f"elbow {r['elbow']}, " if r.get("elbow") else ""
    ax.set_title(f"{name}: {elbow}{r['routes']} routes ({r['cyclic_routes']} cyclic), "
                 f"{len(r['coregular_values'])} coregular values (x)")
    ax.set_xlabel("t")
    ax.set_ylabel(r.get("coordinate", "psi (end-effector orientation), rad"))
    fig.tight_layout()
    part = args.out + ".part"
    fig.savefig(part, dpi=100, format="png")
    os.replace(part, args.out)


if __name__ == "__main__":
    main()
