#!/usr/bin/python3
"""Draws the figures of a seatwin study from the CSV files the study wrote (the one plotting path of the
studies; tools/report/make_report.py draws the run reports the same way).

Usage: /usr/bin/python3 studies/plot_study.py KIND DIR [TITLE]
  cone        DIR/cone_study_{a,b,c,d_thickness,d_port_gap}.csv -> DIR/laser_cone_study_{a,b,c,d,d_gap}.png
  sigma       DIR/mbes_sigma_vs_grazing_binned.csv              -> DIR/mbes_sigma_vs_grazing.png (TITLE)
  laser-wall  DIR/laser_wall_{cone,plane}.csv                  -> DIR/laser_wall_{cone,plane}.png
  laser-accuracy     DIR/accuracy_{wall,prism,fig78_plane,fig78_cone}.csv
                     -> DIR/accuracy_wall.png, accuracy_prism.png, accuracy_fig78.png
  laser-sensitivity  DIR/sensitivity{,_wall}.csv, sensitivity_names.txt
                     -> DIR/sensitivity_ranked.png, sensitivity_wall.png

Deterministic (no timestamps or version strings in the PNGs). Uses only Debian's python3-numpy and
python3-matplotlib. Exit code 0 when every figure was drawn, 1 otherwise (with the reason on stderr).
"""
import pathlib
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PNG_META = {"Software": None}
RED, BLUE, GREEN, GREY = "tab:red", "tab:blue", "tab:green", "0.5"


def read_csv(path):
    """A CSV with a header line as a dict of float columns."""
    a = np.genfromtxt(path, delimiter=",", names=True, ndmin=1)
    return {n: np.atleast_1d(a[n]).astype(float) for n in a.dtype.names}


def figure(title, x_label, y_label, log_y=False):
    fig, ax = plt.subplots(figsize=(8, 5.3), dpi=120)
    ax.set_title(title)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    if log_y:
        ax.set_yscale("log")
    ax.grid(True, which="both", color="0.9")
    return fig, ax


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, metadata=PNG_META)
    plt.close(fig)


def positive(x, y):
    """Log axes: the exact zeros (the planar sheet at incidence 0) are left out."""
    keep = y > 0
    return x[keep], y[keep]


def cone(d, _title):
    a = read_csv(d / "cone_study_a.csv")
    oblique = a["gamma_deg"] > 0  # incidence 0 (planar, both exact to rounding) is left off the log axis
    fig, ax = figure("(a) worst fit error, 35 rays over 55 deg, 100-500 mm",
                     "incidence between laser sheet and viewport normal (deg)",
                     "worst distance to the fitted surface (mm)", log_y=True)
    for key, label, colour in (("plane_worst_mm", "plane", RED), ("cone_worst_mm", "elliptical cone", BLUE),
                               ("concurrent_cone_worst_mm", "cone on the same directions from one point (control)",
                                GREEN)):
        x, y = positive(a["gamma_deg"][oblique], a[key][oblique])
        ax.plot(x, y, "o-", color=colour, markersize=3, label=label)
    ax.plot([22.0, 0.0, 22.0], [0.85, 0.19, 0.19], "s", color=GREY, label="thesis: plane 0.85 at 22, cone <= 0.19")
    ax.legend(loc="best", fontsize=8)
    save(fig, d / "laser_cone_study_a.png")

    b = read_csv(d / "cone_study_b.csv")
    keep = (b["valid"] > 0) & (np.abs(b["v_m"]) <= 3.0)
    fig, ax = figure("(b) 175 deg fan at 0.5 m, incidence -20..20 deg", "u (m), across the stripes",
                     "v (m), along the stripes")
    sc = ax.scatter(b["u_m"][keep], b["v_m"][keep], c=b["alpha_deg"][keep], s=4, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="alpha (deg)")
    save(fig, d / "laser_cone_study_b.png")

    c = read_csv(d / "cone_study_c.csv")
    fig, ax = figure("(c) cone fit cost at 20 deg incidence", "laser aperture (deg)",
                     "final cost 1/2 sum r^2 (mm^2)", log_y=True)
    ax.plot(*positive(c["aperture_deg"], c["cone_cost_mm2"]), "o-", color=BLUE, markersize=3, label="cone cost")
    ax.legend(loc="best", fontsize=8)
    save(fig, d / "laser_cone_study_c.png")

    t = read_csv(d / "cone_study_d_thickness.csv")
    fig, ax = figure("(d) worst errors at 20 deg incidence against viewport thickness", "viewport thickness (m)",
                     "worst fit error (mm)", log_y=True)
    ax.plot(*positive(t["thickness_m"], t["plane_worst_mm"]), "o-", color=RED, markersize=3, label="plane")
    ax.plot(*positive(t["thickness_m"], t["cone_worst_mm"]), "o-", color=BLUE, markersize=3, label="elliptical cone")
    ax.legend(loc="best", fontsize=8)
    save(fig, d / "laser_cone_study_d.png")

    g = read_csv(d / "cone_study_d_port_gap.csv")
    fig, ax = figure("(d) cone worst error at 20 deg against the source-to-port distance D",
                     "virtual source to inner port interface D (mm)", "worst fit error (mm)")
    ax.plot(g["source_to_port_mm"], g["cone_worst_mm"], "o-", color=BLUE, markersize=3, label="elliptical cone")
    ax.legend(loc="best", fontsize=8)
    save(fig, d / "laser_cone_study_d_gap.png")


def sigma(d, title):
    b = read_csv(d / "mbes_sigma_vs_grazing_binned.csv")
    g = 0.5 * (b["grazing_lo_deg"] + b["grazing_hi_deg"])
    fig, ax = figure(title or "MBES range error sigma vs grazing, flat seabed", "grazing angle (deg)",
                     "range error sigma (mm)", log_y=True)
    ax.plot(g, 1e3 * b["measured_sigma_m"], "o", color=RED, markersize=4, label="all noise: measured")
    ax.plot(g, 1e3 * b["reported_sigma_m"], "-", color=RED, label="all noise: reported")
    ax.plot(g, 1e3 * b["noq_measured_sigma_m"], "o", color=BLUE, markersize=4, label="no quantisation: measured")
    ax.plot(g, 1e3 * b["noq_reported_sigma_m"], "-", color=BLUE, label="no quantisation: reported")
    ax.legend(loc="best", fontsize=8)
    save(fig, d / "mbes_sigma_vs_grazing.png")


def laser_wall(d, _title):
    for method in ("cone", "plane"):
        w = read_csv(d / f"laser_wall_{method}.csv")
        fig, ax = figure(f"tank wall at 1 m triangulated with {method}s", "x (m)", "-y (m)")
        sc = ax.scatter(w["x_m"], -w["y_m"], c=w["z_minus_wall_mm"], s=3, cmap="viridis")
        fig.colorbar(sc, ax=ax, label="z - wall (mm)")
        ax.set_aspect("equal", adjustable="datalim")
        save(fig, d / f"laser_wall_{method}.png")


WAYS = (("true calibration, cones", BLUE), ("estimated calibration, cones", GREEN),
        ("estimated calibration, planes", RED), ("true calibration, ray model", GREY))


def laser_accuracy(d, _title):
    w = read_csv(d / "accuracy_wall.csv")
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), dpi=120)
    for ax, key, what in ((axes[0], "mean_abs_mm", "mean"), (axes[1], "max_abs_mm", "max")):
        for k, (label, colour) in enumerate(WAYS):
            for water, style in ((1, "o-"), (0, "s--")):
                keep = (w["way"] == k) & (w["water"] == water)
                if keep.any():
                    ax.plot(w["range_m"][keep], w[key][keep], style, color=colour, markersize=4,
                            label=f"{label}, {'water' if water else 'air'}")
        ax.plot([1.2, 1.2], [4.39, 2.53], "*", color="k", markersize=9, label="thesis: 4.39 water, 2.53 air (far)")
        ax.set(title=f"flat wall: {what} |distance to its best-fit plane|", xlabel="range (m)", ylabel=f"{what} |d| (mm)")
        ax.grid(True, color="0.9")
    axes[0].legend(loc="best", fontsize=6)
    save(fig, d / "accuracy_wall.png")
    p = read_csv(d / "accuracy_prism.csv")
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5), dpi=120)
    for k, (label, colour) in enumerate(WAYS):
        keep = (p["way"] == k) & (p["valid"] > 0)
        axes[0].plot(p["pose"][keep], np.abs(p["edge_error_mm"][keep]), "o-", color=colour, label=label)
        axes[1].plot(p["pose"][keep], np.abs(p["angle_error_deg"][keep]), "o-", color=colour, label=label)
    axes[0].axhline(0.53, color="k", ls=":", label="thesis mean 0.53 mm")
    axes[1].axhline(0.072, color="k", ls=":", label="thesis mean 0.072 deg")
    axes[0].set(title="prism 200 mm edge", xlabel="pose", ylabel="|error| (mm)")
    axes[1].set(title="prism 64 deg angle", xlabel="pose", ylabel="|error| (deg)")
    axes[0].legend(fontsize=7)
    save(fig, d / "accuracy_prism.png")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), dpi=120)
    lo, hi = np.percentile(read_csv(d / "accuracy_fig78_plane.csv")["d_mm"], [2, 98])  # one scale for both
    for ax, method in zip(axes, ("plane", "cone")):
        f = read_csv(d / f"accuracy_fig78_{method}.csv")
        sc = ax.scatter(f["x_m"], -f["y_m"], c=f["d_mm"], s=2, cmap="viridis", vmin=lo, vmax=hi)
        fig.colorbar(sc, ax=ax, label="distance to best-fit plane (mm)")
        ax.set(title=f"wall in water, estimated calibration, {method}s", xlabel="x (m)", ylabel="-y (m)")
        ax.set_aspect("equal", adjustable="datalim")
    save(fig, d / "accuracy_fig78.png")


def laser_sensitivity(d, _title):
    t = read_csv(d / "sensitivity.csv")
    names = (d / "sensitivity_names.txt").read_text().splitlines()
    n = min(len(names), 25)
    fig, ax = plt.subplots(figsize=(9, 0.28 * n + 1.5), dpi=120)
    y = np.arange(n)
    ax.barh(y, t["wall_worst_max_mm"][:n], color=BLUE, label="wall in water: worst max |d| (mm)")
    ax.barh(y + 0.4, t["edge_mean_mm"][:n], height=0.4, color=RED, label="prism edge mean |error| (mm)")
    ax.set_yticks(y + 0.2)
    ax.set_yticklabels(names[:n], fontsize=7)
    ax.invert_yaxis()
    ax.set_title("miscalibration: what each error costs (ranked)")
    ax.legend(fontsize=7)
    save(fig, d / "sensitivity_ranked.png")
    w = read_csv(d / "sensitivity_wall.csv")
    fig, ax = figure("wall in water against range, perturbed truth (cones, no noise)", "range (m)", "max |d| (mm)")
    for i, name in enumerate(names):
        if name.startswith("laser_port.tilt") or name.startswith("none") or i < 4:
            keep = w["rank"] == i
            ax.plot(w["range_m"][keep], w["max_abs_mm"][keep], "o-", markersize=3, label=name)
    ax.plot([1.2], [4.39], "*", color="k", markersize=9, label="thesis 4.39 mm (water, far)")
    ax.legend(fontsize=6, loc="best")
    save(fig, d / "sensitivity_wall.png")


KINDS = {"cone": cone, "sigma": sigma, "laser-wall": laser_wall, "laser-accuracy": laser_accuracy,
         "laser-sensitivity": laser_sensitivity}


def main(argv):
    if len(argv) < 3 or argv[1] not in KINDS:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        KINDS[argv[1]](pathlib.Path(argv[2]), argv[3] if len(argv) > 3 else "")
    except Exception as e:  # noqa: BLE001 - the study reports the reason and keeps its CSVs
        print(f"plot_study.py {argv[1]}: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
