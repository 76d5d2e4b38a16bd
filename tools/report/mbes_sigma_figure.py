#!/usr/bin/python3
"""The σ-vs-grazing figure of docs/mbes.md: measured and reported multibeam range-error σ per grazing bin.

usage: mbes_sigma_figure.py STUDY_DIR OUT.png
STUDY_DIR is what `seatwin mbes sigma-study --out STUDY_DIR` writes; the figure reads its
mbes_sigma_vs_grazing_binned.csv (per 5° grazing bin: measured and reported σ with every noise source on, and
without range quantisation) and draws both configurations, measured as markers and reported as lines, with the
ratio reported / measured below.
"""
import csv
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_bins(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    rows = read_bins(pathlib.Path(argv[0]) / "mbes_sigma_vs_grazing_binned.csv")
    grazing = [0.5 * (r["grazing_lo_deg"] + r["grazing_hi_deg"]) for r in rows]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    for prefix, label, colour in (("", "all noise (quantised to c/2B)", "tab:blue"),
                                  ("noq_", "no quantisation", "tab:orange")):
        measured = [1e3 * r[prefix + "measured_sigma_m"] for r in rows]
        reported = [1e3 * r[prefix + "reported_sigma_m"] for r in rows]
        top.plot(grazing, measured, "o", color=colour, label=f"{label}: measured")
        top.plot(grazing, reported, "-", color=colour, label=f"{label}: reported")
        bottom.plot(grazing, [r[prefix + "ratio"] for r in rows], "o-", color=colour, label=label)
    top.set_yscale("log")
    top.set_ylabel("range-error σ (mm)")
    top.grid(alpha=0.3, which="both")
    top.legend(fontsize=8)
    bottom.axhspan(0.95, 1.05, color="gray", alpha=0.15)
    bottom.axhline(1.0, color="gray", lw=0.8)
    bottom.set_ylabel("reported / measured")
    bottom.set_xlabel("grazing angle (°)")
    bottom.grid(alpha=0.3)
    fig.suptitle("Multibeam range σ against grazing angle (default sonar, flat seabed at 20–21 m)")
    fig.tight_layout()
    fig.savefig(argv[1], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
