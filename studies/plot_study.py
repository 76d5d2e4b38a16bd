#!/usr/bin/python3
"""Draws the figures of a seatwin study from the CSV files the study wrote (the one plotting path of the
studies; tools/report/make_report.py draws the run reports the same way).

Usage: /usr/bin/python3 studies/plot_study.py KIND DIR [TITLE]
  cone        DIR/cone_study_{a,b,c,d_thickness,d_port_gap}.csv -> DIR/laser_cone_study_{a,b,c,d,d_gap}.png
  sigma       DIR/mbes_sigma_vs_grazing_binned.csv              -> DIR/mbes_sigma_vs_grazing.png (TITLE)
  laser-wall  DIR/laser_wall_{cone,plane}.csv                  -> DIR/laser_wall_{cone,plane}.png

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


KINDS = {"cone": cone, "sigma": sigma, "laser-wall": laser_wall}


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
