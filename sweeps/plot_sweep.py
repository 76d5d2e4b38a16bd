#!/usr/bin/python3
"""Draws the report of a collected sweep: DIR/report/index.html plus PNGs (`seatwin sweep collect DIR`).

Usage: /usr/bin/python3 sweeps/plot_sweep.py DIR

Reads DIR/sweep.json (the statistics of sweeps/collect.h) and DIR/shards.csv (one row per shard). Draws
  - dr_vs_slam.png: each headline metric over all shards, DR and SLAM side by side: every shard's value,
    the mean and its 95 % bootstrap interval;
  - axis_<k>.png: for each axis, each headline metric's mean and 95 % interval against the axis value;
  - nees.png: per shard the mean NEES of DR, SLAM and the registrations against their consistency intervals.
Deterministic (no timestamps in the PNG metadata). Uses only Debian's python3-numpy and python3-matplotlib,
the house plotting path of tools/report/make_report.py.
"""
import csv
import html
import json
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PNG_META = {"Software": None}
COLOURS = {"dr": "tab:red", "slam": "tab:blue"}
HEADLINE = ["ate_rmse_m", "map_to_truth_mean_m", "cbee", "cells", "final_error_m", "rpe_rmse_m"]


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata=PNG_META)
    plt.close(fig)


def number(text):
    try:
        v = float(text)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def stat(group, name):
    return group["metrics"].get(name)


def plot_dr_vs_slam(all_group, rows, out):
    metrics = [m for m in HEADLINE if stat(all_group, "dr." + m) and stat(all_group, "slam." + m)]
    if not metrics:
        return None
    fig, axes = plt.subplots(1, len(metrics), figsize=(3.0 * len(metrics), 3.4), squeeze=False)
    for ax, m in zip(axes[0], metrics):
        for k, est in enumerate(("dr", "slam")):
            values = [number(r.get(est + "." + m)) for r in rows]
            values = [v for v in values if v is not None]
            ax.plot([k + 0.25 * ((i % 7) / 6.0 - 0.5) for i in range(len(values))], values, ".",
                    color=COLOURS[est], alpha=0.35)
            s = stat(all_group, est + "." + m)
            if s["mean"] is not None and s["ci95"][0] is not None:
                ax.errorbar([k + 0.3], [s["mean"]], yerr=[[s["mean"] - s["ci95"][0]], [s["ci95"][1] - s["mean"]]],
                            fmt="o", color="k", capsize=4)
        win = stat(all_group, "slam_beats_dr." + m)
        ax.set_xticks([0, 1], ["DR", "SLAM"])
        ax.set_title(m + (f"\nSLAM better in {100 * win['mean']:.0f} %" if win else ""), fontsize=9)
        ax.grid(alpha=0.3)
    save(fig, out)
    return out.name


def plot_axis(groups, axis, k, out):
    mine = [g for g in groups if g["axis"] == axis]
    xs = [number(g["value"]) for g in mine]
    numeric = all(x is not None for x in xs)
    positions = xs if numeric else list(range(len(mine)))
    metrics = [m for m in HEADLINE if any(stat(g, "dr." + m) for g in mine)]
    if not metrics:
        return None
    fig, axes = plt.subplots(1, len(metrics), figsize=(3.2 * len(metrics), 3.2), squeeze=False)
    for ax, m in zip(axes[0], metrics):
        for est in ("dr", "slam"):
            pts = [(x, stat(g, est + "." + m)) for x, g in zip(positions, mine) if stat(g, est + "." + m)]
            pts = [(x, s) for x, s in pts if s["mean"] is not None and s["ci95"][0] is not None]
            if not pts:
                continue
            ax.errorbar([x for x, _ in pts], [s["mean"] for _, s in pts],
                        yerr=[[s["mean"] - s["ci95"][0] for _, s in pts], [s["ci95"][1] - s["mean"] for _, s in pts]],
                        fmt="o-", color=COLOURS[est], capsize=3, label=est.upper())
        if not numeric:
            ax.set_xticks(positions, [g["value"] for g in mine], rotation=30, fontsize=7)
        ax.set_xlabel(axis, fontsize=7)
        ax.set_title(m, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    save(fig, out)
    return out.name


NEES_FAMILIES = [("dr.nees_mean", "DR submap poses (d = 6)", "dr"),
                 ("slam.nees_mean", "SLAM submap poses (d = 6)", "slam"),
                 ("slam.picp_nees_mean", "registrations q̂ (d = dof)", None)]


def plot_nees(rows, out):
    """Per shard the mean NEES of each estimate with the 95 % interval of that mean for a consistent
    estimator with the shard's sample count (metrics.json <prefix>_lo95, _hi95)."""
    present = [f for f in NEES_FAMILIES if any(number(r.get(f[0])) is not None for r in rows)]
    if not present:
        return None
    fig, axes = plt.subplots(len(present), 1, figsize=(6.5, 2.4 * len(present)), squeeze=False)
    for ax, (key, label, colour) in zip(axes[:, 0], present):
        xs, values, lo, hi = [], [], [], []
        for k, r in enumerate(rows):
            v, a, b = number(r.get(key)), number(r.get(key + "_lo95")), number(r.get(key + "_hi95"))
            if v is None:
                continue
            xs.append(k)
            values.append(v)
            lo.append(a if a is not None else float("nan"))
            hi.append(b if b is not None else float("nan"))
        inside = sum(1 for v, a, b in zip(values, lo, hi) if a <= v <= b)
        ax.fill_between(xs, lo, hi, step="mid", color="0.8", label="consistent: 95 % interval of the mean")
        ax.plot(xs, values, "o", ms=3, color=COLOURS.get(colour, "C2"),
                label=f"{label}: mean NEES per shard ({inside} of {len(values)} inside)")
        ax.set_yscale("log")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[-1][0].set_xlabel("shard")
    save(fig, out)
    return out.name


def fmt(v):
    return "–" if v is None else f"{v:.4g}"


def summary_table(group):
    lines = ["<table><tr><th>metric</th><th>n</th><th>mean</th><th>median</th><th>std</th><th>95 % CI of the mean</th></tr>"]
    for name, s in group["metrics"].items():
        ci = s["ci95"]
        lines.append(f"<tr><td>{html.escape(name)}</td><td>{s['n']}</td><td>{fmt(s['mean'])}</td>"
                     f"<td>{fmt(s['median'])}</td><td>{fmt(s['std'])}</td><td>[{fmt(ci[0])}, {fmt(ci[1])}]</td></tr>")
    lines.append("</table>")
    return "\n".join(lines)


def main(argv):
    if len(argv) != 2:
        print(__doc__)
        return 2
    root = pathlib.Path(argv[1])
    sweep = json.loads((root / "sweep.json").read_text())
    with open(root / "shards.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("complete") == "1"]
    out = root / "report"
    out.mkdir(exist_ok=True)
    images = [plot_dr_vs_slam(sweep["groups"][0], rows, out / "dr_vs_slam.png")]
    for k, axis in enumerate(sweep["axes"]):
        images.append(plot_axis(sweep["groups"], axis, k, out / f"axis_{k}.png"))
    images.append(plot_nees(rows, out / "nees.png"))
    page = ["<!doctype html><html><head><meta charset='utf-8'><title>seatwin sweep</title>",
            "<style>body{font-family:sans-serif;margin:2em}td,th{padding:2px 8px;text-align:right}"
            "td:first-child{text-align:left}</style></head><body>",
            f"<h1>Sweep: {sweep['complete']} of {sweep['shards']} shards</h1>",
            f"<p>Bootstrap: {sweep['bootstrap']['resamples']} resamples, seed {sweep['bootstrap']['seed']}. "
            f"Axes: {html.escape(', '.join(sweep['axes']) or 'none (seeds only)')}.</p>"]
    if sweep["missing"]:
        page.append(f"<p>Missing shards: {sweep['missing']}</p>")
    page += [f"<img src='{name}'><br>" for name in images if name]
    page += ["<h2>All shards</h2>", summary_table(sweep["groups"][0])]
    for g in sweep["groups"][1:]:
        page += [f"<h2>{html.escape(g['axis'])} = {html.escape(g['value'])}</h2>", summary_table(g)]
    page.append("</body></html>")
    (out / "index.html").write_text("\n".join(page) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
