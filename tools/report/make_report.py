#!/usr/bin/python3
"""Builds the report of a seatwin run directory: report/index.html plus PNGs.

Usage: /usr/bin/python3 tools/report/make_report.py RUN_DIR

Reads (whatever is present): truth/trajectory.tum, est/{dr,slam,usbl}.tum, est/{dr,slam}_map.ply,
est/truth_map.ply, metrics.json. The page opens with the comparison table (tools/report/thesis.py). Writes report/*.png and report/index.html, each whole or not at all (a temporary renamed over it). Deterministic: the same run
gives byte-identical PNGs (no timestamps in the metadata). Uses only Debian's python3-numpy and
python3-matplotlib.
"""
import html
import json
import os
import pathlib
import sys
import traceback

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from thesis import comparison_rows  # noqa: E402

PNG_META = {"Software": None}  # keep PNGs free of version strings / timestamps
COLOURS = {"truth": "k", "dr": "tab:red", "slam": "tab:blue", "usbl": "tab:green"}


def read_tum(path):
    if not path.exists():
        return None
    a = np.loadtxt(path, comments="#", usecols=(0, 1, 2, 3), ndmin=2)
    return a if a.size else None


def read_ply(path):
    """Binary little-endian PLY with float/int vertex properties (as seatwin writes them)."""
    if not path.exists():
        return None
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    count = 0
    props = []
    types = {"float": "<f4", "double": "<f8", "int": "<i4", "uint": "<u4", "uchar": "u1", "int32": "<i4",
             "float32": "<f4", "uint8": "u1", "float64": "<f8"}
    for line in header:
        parts = line.split()
        if parts[:2] == ["element", "vertex"]:
            count = int(parts[2])
        elif parts[0] == "property":
            props.append((parts[2], types[parts[1]]))
    arr = np.frombuffer(data[end:], dtype=np.dtype(props), count=count)
    return arr


def write_atomically(path, write):
    """Writes a report file whole or not at all: `write(tmp)` fills a temporary beside `path`, which is then
    renamed over it (a full disk or a kill leaves the old file or none, never a truncated one)."""
    path = pathlib.Path(path)
    tmp = path.with_name("." + path.name + ".tmp")
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def save(fig, path):
    try:
        write_atomically(path, lambda tmp: fig.savefig(tmp, dpi=110, metadata=PNG_META, format="png"))
    finally:
        plt.close(fig)


def read_usbl(path):
    if not path.exists():
        return None
    rows = [l.split(",") for l in path.read_text().splitlines()[1:] if l]
    pts = np.array([[float(r[5]), float(r[6])] for r in rows if r[1] == "1"]) if rows else None
    return pts if pts is not None and len(pts) else None


def plot_trajectories(run, out, trajs):
    fig, ax = plt.subplots(figsize=(6.4, 5.2), layout="constrained")
    usbl = read_usbl(run / "sensors/usbl/usbl.csv")
    if usbl is not None:
        ax.scatter(usbl[:, 1], usbl[:, 0], s=6, c="tab:green", alpha=0.5, label="USBL fixes")
    for name, t in trajs.items():
        # NED: plot east (y) horizontally and north (x) vertically
        ax.plot(t[:, 2], t[:, 1], color=COLOURS.get(name, None), lw=1.2 if name != "truth" else 2.0,
                label=name, alpha=0.9)
    ax.set_xlabel("east y (m)")
    ax.set_ylabel("north x (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Top view: trajectories")
    save(fig, out / "trajectories.png")


def plot_error_vectors(out, truth, trajs):
    """Top view of the truth with each estimate's position error as arrows (est − truth, magnified so the
    largest is a tenth of the track's extent), every n-th sample: DR, SLAM and USBL tell apart even when the
    tracks overlap at the plot's scale."""
    est = {n: t for n, t in trajs.items() if n != "truth"}
    if not est:
        return
    fig, ax = plt.subplots(figsize=(6.4, 5.2), layout="constrained")
    ax.plot(truth[:, 2], truth[:, 1], color="k", lw=1.0, label="truth", alpha=0.8)
    extent = max(np.ptp(truth[:, 1]), np.ptp(truth[:, 2]), 1.0)
    errs = {}
    for name, t in est.items():
        inside = (t[:, 0] >= truth[0, 0]) & (t[:, 0] <= truth[-1, 0])
        tt = t[inside]
        if len(tt) == 0:
            continue
        step = max(1, len(tt) // 60)
        tt = tt[::step]
        p_true = interp_truth(truth, tt[:, 0])
        errs[name] = (p_true, tt[:, 1:4] - p_true)
    largest = max((np.linalg.norm(e[:, :2], axis=1).max() for _, e in errs.values()), default=0.0)
    scale = 0.1 * extent / largest if largest > 0 else 1.0
    for name, (p_true, e) in errs.items():
        ax.quiver(p_true[:, 1], p_true[:, 0], e[:, 1] * scale, e[:, 0] * scale, angles="xy", scale_units="xy",
                  scale=1.0, color=COLOURS.get(name, None), width=0.003, label=f"{name} error", alpha=0.85)
    ax.set_xlabel("east y (m)")
    ax.set_ylabel("north x (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"Horizontal position error (arrows ×{scale:.3g}: est − truth)")
    save(fig, out / "error_vectors.png")


def interp_truth(truth, t):
    return np.stack([np.interp(t, truth[:, 0], truth[:, k]) for k in (1, 2, 3)], axis=1)


def plot_errors(out, truth, trajs):
    fig, ax = plt.subplots(figsize=(6.4, 3.6), layout="constrained")
    for name, t in trajs.items():
        if name == "truth":
            continue
        inside = (t[:, 0] >= truth[0, 0]) & (t[:, 0] <= truth[-1, 0])
        tt = t[inside]
        err = np.linalg.norm(tt[:, 1:4] - interp_truth(truth, tt[:, 0]), axis=1)
        ax.plot(tt[:, 0], err, color=COLOURS.get(name, None), label=name, lw=1.0)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("position error (m)")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Position error against truth")
    save(fig, out / "position_error.png")


class Gridder:
    """The cell of every point of one map, computed once; mean(values) per cell for any values."""

    def __init__(self, points, cell, extent):
        x0, x1, y0, y1 = extent
        self.nx = max(1, int(np.ceil((x1 - x0) / cell)))
        self.ny = max(1, int(np.ceil((y1 - y0) / cell)))
        # (np.minimum/np.maximum in place: what np.clip computes, without its slow path)
        ix = ((points[:, 0] - x0) / cell).astype(int)
        np.minimum(np.maximum(ix, 0, out=ix), self.nx - 1, out=ix)
        iy = ((points[:, 1] - y0) / cell).astype(int)
        np.minimum(np.maximum(iy, 0, out=iy), self.ny - 1, out=iy)
        self.flat = ix * self.ny + iy
        self.count = np.bincount(self.flat, minlength=self.nx * self.ny).reshape(self.nx, self.ny).astype(float)

    def mean(self, values):
        # bincount: the sums of np.add.at, in the same order, far faster
        s = np.bincount(self.flat, weights=np.asarray(values, dtype=float),
                        minlength=self.nx * self.ny).reshape(self.nx, self.ny)
        with np.errstate(invalid="ignore"):
            g = s / self.count
        g[self.count == 0] = np.nan
        return g


def grid_map(points, values, cell, extent):
    return Gridder(points, cell, extent).mean(values)


def map_extent(maps):
    pts_all = np.concatenate([np.stack([m["x"], m["y"]], axis=1) for m in maps.values()])
    return (pts_all[:, 0].min(), pts_all[:, 0].max() + 1e-6, pts_all[:, 1].min(), pts_all[:, 1].max() + 1e-6)


def plot_bathymetry(out, maps, grids, extent):
    zs = np.concatenate([m["z"] for m in maps.values()])
    vmin, vmax = np.percentile(zs, [1, 99])
    fig, axes = plt.subplots(1, len(maps), figsize=(4.4 * len(maps), 4.2), squeeze=False, layout="constrained")
    for ax, (name, m) in zip(axes[0], maps.items()):
        g = grids[name].mean(m["z"])
        im = ax.imshow(g, origin="lower", extent=(extent[2], extent[3], extent[0], extent[1]), cmap="viridis_r",
                       vmin=vmin, vmax=vmax, interpolation="nearest")
        ax.set_title(f"{name} bathymetry")
        ax.set_xlabel("east y (m)")
        ax.set_ylabel("north x (m)")
    fig.colorbar(im, ax=axes[0].tolist(), label="depth z (m, down)")
    save(fig, out / "bathymetry.png")


def error_maps(maps):
    return {n: m for n, m in maps.items() if "truth_dist_m" in (m.dtype.names or ())}


def plot_map_to_truth(out, maps, grids, extent):
    """Map-to-truth error maps, when the distances are stored."""
    err_maps = error_maps(maps)
    if not err_maps:
        return
    fig, axes = plt.subplots(1, len(err_maps), figsize=(4.4 * len(err_maps), 4.2), squeeze=False, layout="constrained")
    vmax_e = max(np.percentile(m["truth_dist_m"], 99) for m in err_maps.values()) + 1e-6
    for ax, (name, m) in zip(axes[0], err_maps.items()):
        g = grids[name].mean(m["truth_dist_m"])
        im = ax.imshow(g, origin="lower", extent=(extent[2], extent[3], extent[0], extent[1]), cmap="magma",
                       vmin=0, vmax=vmax_e, interpolation="nearest")
        ax.set_title(f"{name}: distance to true surface")
        ax.set_xlabel("east y (m)")
        ax.set_ylabel("north x (m)")
    fig.colorbar(im, ax=axes[0].tolist(), label="m")
    save(fig, out / "map_to_truth.png")


def plot_consistency(out, maps, grids, extent):
    """Per-cell depth std (consistency) maps."""
    fig, axes = plt.subplots(1, len(maps), figsize=(4.4 * len(maps), 4.2), squeeze=False, layout="constrained")
    for ax, (name, m) in zip(axes[0], maps.items()):
        mean = grids[name].mean(m["z"])
        mean2 = grids[name].mean(m["z"] ** 2)
        std = np.sqrt(np.maximum(mean2 - mean ** 2, 0))
        im = ax.imshow(std, origin="lower", extent=(extent[2], extent[3], extent[0], extent[1]), cmap="inferno",
                       vmin=0, vmax=max(0.05, np.nanpercentile(std, 99) if np.isfinite(std).any() else 0.05),
                       interpolation="nearest")
        ax.set_title(f"{name}: per-cell depth std (1 m cells)")
        ax.set_xlabel("east y (m)")
        ax.set_ylabel("north x (m)")
    fig.colorbar(im, ax=axes[0].tolist(), label="depth standard deviation (m)")
    save(fig, out / "consistency.png")


def plot_maps(out, maps, cell):
    extent = map_extent(maps)
    grids = {name: Gridder(np.stack([m["x"], m["y"]], axis=1), cell, extent) for name, m in maps.items()}
    plot_bathymetry(out, maps, grids, extent)
    plot_map_to_truth(out, maps, grids, extent)
    plot_consistency(out, maps, grids, extent)


def slice_bounds(maps):
    """The depth band of the horizontal slice, or None when the maps are too flat for one (2.5D)."""
    zs = np.concatenate([m["z"] for m in maps.values()])
    z0, z50 = np.percentile(zs, [0.5, 50])
    lo, hi = z0 + 0.2 * (z50 - z0), z0 + 0.7 * (z50 - z0)
    return None if hi - lo < 1.0 else (lo, hi)


def plot_slice(out, maps, bounds):
    """Top view of a horizontal slice of each map (the walls of a 3D scene: a drifting map shows them twice)."""
    lo, hi = bounds
    fig, axes = plt.subplots(1, len(maps), figsize=(4.4 * len(maps), 4.2), squeeze=False, layout="constrained")
    for ax, (name, m) in zip(axes[0], maps.items()):
        sel = (m["z"] >= lo) & (m["z"] <= hi)
        ax.scatter(m["y"][sel], m["x"][sel], s=0.3, c=m["submap"][sel] if "submap" in m.dtype.names else "k",
                   cmap="tab20", alpha=0.6)
        ax.set_title(f"{name}: points with z in [{lo:.1f}, {hi:.1f}] m")
        ax.set_xlabel("east y (m)")
        ax.set_ylabel("north x (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    save(fig, out / "slice.png")


def run_groups(groups):
    """Runs groups of figure jobs: every group but the last in a forked child, the last here, when the machine
    has two cores or more (each figure is still drawn by one process alone: the same PNGs)."""
    groups = [g for g in groups if g]
    if len(groups) < 2 or not hasattr(os, "fork") or len(os.sched_getaffinity(0)) < 2:
        for g in groups:
            for job in g:
                job()
        return
    sys.stdout.flush()
    sys.stderr.flush()
    pids = []
    for g in groups[:-1]:
        pid = os.fork()
        if pid == 0:
            code = 0
            try:
                for job in g:
                    job()
            except BaseException:  # noqa: B036 (report and leave: the parent fails the report)
                traceback.print_exc()
                code = 1
            finally:
                os._exit(code)
        pids.append(pid)
    try:
        for job in groups[-1]:
            job()
    finally:
        failed = [pid for pid in pids if os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]) != 0]
    if failed:
        raise RuntimeError("a report worker failed")


def main():
    run = pathlib.Path(sys.argv[1])
    out = run / "report"
    out.mkdir(parents=True, exist_ok=True)
    truth = read_tum(run / "truth/trajectory.tum")
    trajs = {}
    if truth is not None:
        trajs["truth"] = truth
    for name in ("dr", "usbl", "slam"):
        t = read_tum(run / f"est/{name}.tum")
        if t is not None:
            trajs[name] = t
    maps = {}
    for name in ("truth", "dr", "slam"):
        m = read_ply(run / f"est/{name}_map.ply")
        if m is not None and len(m) > 0:
            maps[name] = m
    # the figures (in the order of the page), drawn on two processes: the maps' on one, the rest on the other
    images, mine, forked = [], [], []
    if trajs:
        mine.append(lambda: plot_trajectories(run, out, trajs))
        images.append(("trajectories.png", "Top-view trajectories (truth, dead reckoning, SLAM, USBL)"))
    if truth is not None and len(trajs) > 1:
        mine.append(lambda: plot_error_vectors(out, truth, trajs))
        images.append(("error_vectors.png", "Position error vectors on the true track (DR, SLAM, USBL apart)"))
        mine.append(lambda: plot_errors(out, truth, trajs))
        images.append(("position_error.png", "Position error against time"))
    if maps:
        extent = map_extent(maps)
        grids = {name: Gridder(np.stack([m["x"], m["y"]], axis=1), 1.0, extent) for name, m in maps.items()}
        forked.append(lambda: plot_bathymetry(out, maps, grids, extent))
        images.append(("bathymetry.png", "Bathymetric maps"))
        if error_maps(maps):
            forked.append(lambda: plot_map_to_truth(out, maps, grids, extent))
            images.append(("map_to_truth.png", "Distance of each map point to the true surface"))
        mine.append(lambda: plot_consistency(out, maps, grids, extent))
        images.append(("consistency.png", "Per-cell depth spread (a map seen twice shows up here)"))
        measured = {n: m for n, m in maps.items() if n != "truth"}
        bounds = slice_bounds(measured) if measured else None
        if bounds is not None:
            mine.append(lambda: plot_slice(out, measured, bounds))
            images.append(("slice.png", "Horizontal slice of the maps, coloured by submap (walls seen twice show up here)"))
    run_groups([forked, mine])
    metrics = {}
    if (run / "metrics.json").exists():
        metrics = json.loads((run / "metrics.json").read_text())
    manifest = json.loads((run / "manifest.json").read_text()) if (run / "manifest.json").exists() else {}
    table = comparison_rows(metrics, str(manifest.get("scenario_name", run.name)))
    compare = "\n".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in table)
    rows = "\n".join(f"<tr><td>{html.escape(k)}</td><td>{'null' if v is None else format(v, '.6g')}</td></tr>"
                     if v is None or isinstance(v, (int, float))
                     else f"<tr><td>{html.escape(k)}</td><td>{html.escape(str(v))}</td></tr>"
                     for k, v in metrics.items())
    figs = "\n".join(f'<figure><img src="{f}" alt="{html.escape(c)}"><figcaption>{html.escape(c)}</figcaption></figure>'
                     for f, c in images)
    name = html.escape(str(manifest.get("scenario_name", run.name)))
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>seatwin run: {name}</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}
table{{border-collapse:collapse}}td{{border:1px solid #ccc;padding:2px 8px;font-family:monospace}}
figure{{margin:1em 0}}img{{max-width:100%}}</style></head>
<body><h1>seatwin run: {name}</h1>
<p>seed {html.escape(str(manifest.get("random_seed", "?")))} · seatwin {html.escape(str(manifest.get("seatwin_version", "?")))}
{html.escape(str(manifest.get("source_revision", "")))}</p>
<h2>Comparison</h2><table>{compare}</table>
<p>Percentages: change against dead reckoning. Truth-posed floor: the same soundings placed with the true poses
and mounts (what sensing alone leaves); excess removed = (DR − SLAM) / (DR − floor), n/a where DR is within 5 %
of the floor; NEES two-sided: the fraction in [χ²₆(0.025), χ²₆(0.975)], 0.95 when consistent
(<code>docs/metrics.md</code>).</p>
<h2>All metrics</h2><table>{rows}</table>
<h2>Figures</h2>{figs}
<p>Files: see <code>docs/dataset.md</code> and <code>docs/metrics.md</code> in the seatwin sources.</p>
</body></html>
"""
    write_atomically(out / "index.html", lambda tmp: tmp.write_text(page))
    return 0


if __name__ == "__main__":
    sys.exit(main())
