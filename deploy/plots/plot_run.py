#!/usr/bin/env python3
"""Draws DIR/run.png (or run.svg) from a run's trajectory.csv, errors.csv and summary.json (the
DESIGN.md contract): initial and final formation with the sensing graph, trajectories, and
errors over time.

usage: plot_run.py DIR [SCENARIO] [--format png|svg] [--data DATA]

--data DATA reads trajectory.csv, errors.csv and summary.json from DATA instead of DIR (what
`sextant plot` converts from DIR/run.mcap when the CSVs are not there); the picture goes into
DIR either way.

In an SVG the parts have ids: trajectory-<agent>, initial-edge-<k> and final-edge-<k> (edge k
of the sensing graph), initial-agents, final-agents, bearing-error, sync-error (frameless).
"""
import argparse
import csv
import json
import os

import plot_common
import matplotlib.pyplot as plt  # noqa: E402  (after plot_common chose the backend)


def read_trajectory(path):
    frames = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            t = float(row["t"])
            frames.setdefault(t, {})[int(row["agent"])] = (
                [float(row["px"]), float(row["py"]), float(row["pz"])],
                [float(row["qw"]), float(row["qx"]), float(row["qy"]), float(row["qz"])],
            )
    times = sorted(frames)
    return times, [frames[t] for t in times]


def read_edges(scenario_path):
    if not scenario_path or not os.path.exists(scenario_path):
        return []
    try:
        import yaml  # optional
    except ImportError:
        return []
    with open(scenario_path) as f:
        doc = yaml.safe_load(f)
    formation = doc.get("formation")
    if isinstance(formation, str):
        with open(os.path.join(os.path.dirname(scenario_path), formation)) as f:
            formation = yaml.safe_load(f)
    return [tuple(e) for e in formation.get("edges", [])]


def read_errors(path):
    ts, bearing, sync = [], [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            ts.append(float(row["t"]))
            bearing.append(float(row["bearing_error"]))
            sync.append(float(row["sync_error"]))
    return ts, bearing, sync


def main():
    parser = argparse.ArgumentParser(description="Draws the picture of a run's outputs.")
    parser.add_argument("dir")
    parser.add_argument("scenario", nargs="?")
    plot_common.add_format_argument(parser)
    parser.add_argument("--data", help="directory of the CSVs and summary.json (default DIR)")
    args = parser.parse_args()
    out_dir, scenario = args.dir, args.scenario
    data_dir = args.data or out_dir
    times, frames = read_trajectory(os.path.join(data_dir, "trajectory.csv"))
    with open(os.path.join(data_dir, "summary.json")) as f:
        summary = json.load(f)
    edges = read_edges(scenario)
    three_d = summary.get("dimension", 2) >= 3
    agents = sorted(frames[0])

    fig = plt.figure(figsize=(13, 4.8))
    ax = fig.add_subplot(1, 3, (1, 2), projection="3d" if three_d else None)
    for i in agents:
        xs = [fr[i][0][0] for fr in frames]
        ys = [fr[i][0][1] for fr in frames]
        zs = [fr[i][0][2] for fr in frames]
        style = dict(color="0.6", lw=0.8, gid="trajectory-%d" % i)
        if three_d:
            ax.plot(xs, ys, zs, **style)
        else:
            ax.plot(xs, ys, **style)
    for frame, style, label in ((frames[0], "--", "initial"), (frames[-1], "-", "final")):
        for k, (i, j) in enumerate(edges):
            a, b = frame[i][0], frame[j][0]
            kw = dict(color="tab:blue" if label == "final" else "tab:gray", ls=style, lw=1.2,
                      label=label if k == 0 else None, gid="%s-edge-%d" % (label, k))
            if three_d:
                ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], **kw)
            else:
                ax.plot([a[0], b[0]], [a[1], b[1]], **kw)
        pts = [frame[i][0] for i in agents]
        kw = dict(s=18, color="k" if label == "final" else "0.5", gid=label + "-agents")
        if three_d:
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], [p[2] for p in pts], **kw)
        else:
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], **kw)
    if not three_d:
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("%s: %s law, %d agents (%s)" % (summary.get("scenario", ""),
                 summary.get("law", ""), len(agents), summary.get("mode", "")))
    if edges:
        ax.legend(loc="best")

    ax2 = fig.add_subplot(1, 3, 3)
    ts, bearing, sync = read_errors(os.path.join(data_dir, "errors.csv"))
    ax2.semilogy(ts, [max(b, 1e-16) for b in bearing], label="bearing error max |g_ij - g*_ij|",
                 gid="bearing-error")
    if summary.get("law") == "frameless":
        ax2.semilogy(ts, [max(s, 1e-16) for s in sync], label="sync error max |Qi^T Qj - I|_F",
                     gid="sync-error")
    ax2.axhline(summary.get("convergence_tolerance", 1e-3), color="0.5", ls=":",
                label="tolerance")
    ax2.set_xlabel("t [s]")
    ax2.set_title("converged" if summary.get("converged") else "not converged")
    ax2.legend(loc="best", fontsize=8)
    fig.tight_layout()
    plot_common.save(fig, os.path.join(out_dir, "run." + args.format), args.format, dpi=110)


if __name__ == "__main__":
    main()
