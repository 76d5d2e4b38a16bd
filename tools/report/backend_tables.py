#!/usr/bin/python3
"""The SLAM back ends side by side, beside the thesis (docs/slam.md "EKF and pose graph"; issue 22).

usage: backend_tables.py OUT_DIR [BACKEND_A BACKEND_B]   (default: ekf graph)
       backend_tables.py OUT_DIR --ekf   (every finished run, its own (EKF) figures alone, no copies needed)
OUT_DIR as tools/report/backend-runs.sh leaves it: OUT_DIR/<scenario>[_seed<N>].<backend>/metrics.json and
.<backend>.time (user CPU s of `seatwin slam`); without a copy RUN.ekf the EKF column is RUN itself (the default
back end; `seatwin run`'s figures equal `seatwin slam` + `seatwin eval`'s, docs/slam.md), CPU then "–". Prints Markdown: one row per scenario and seed with both back ends
("a / b") and the thesis's SLAM-vs-DR change where it has one; then the issue's goals counted over the rows.
Only the standard library."""
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from thesis import THESIS, THESIS_METRIC, base_name  # noqa: E402


def load(out, run, be):
    p = os.path.join(out, "%s.%s" % (run, be), "metrics.json")
    if not os.path.isfile(os.path.join(out, "%s.%s.done" % (run, be))):  # (a copy still being made)
        p = ""
    if not os.path.isfile(p) and be == "ekf":
        p = os.path.join(out, run, "metrics.json")  # the run itself: the EKF is the default back end
    if not os.path.isfile(p):
        return None
    with open(p) as f:
        return json.load(f)


def cpu(out, run, be):
    try:
        with open(os.path.join(out, "%s.%s.time" % (run, be))) as f:
            return float(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return float("nan")


def fmt(v, d=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if abs(v) >= 100:
        return "%.0f" % v
    return "%.*f" % (d, v)


def ratio(m, a, b):
    if m is None or m.get(a) is None or not m.get(b):
        return None
    return m[a] / m[b]


def change_pct(m, key):
    r = ratio(m, "slam." + key, "dr." + key)
    return None if r is None else 100.0 * (r - 1.0)


def pair(a, b, f):
    return "%s / %s" % (f(a), f(b))


def row(out, run, bes):
    ms = [load(out, run, be) for be in bes]
    if any(m is None for m in ms):
        return None, ms
    a, b = ms
    name = base_name(run)
    seed = re.search(r"_seed(\d+)$", run)
    th = THESIS_METRIC.get(name, {})
    g = lambda m, k: m.get(k)  # noqa: E731
    cells = [
        re.sub(r"_seed\d+$", "", run), seed.group(1) if seed else "own", fmt(a["dr.ate_rmse_m"]),
        pair(a["slam.ate_rmse_m"], b["slam.ate_rmse_m"], fmt),
        pair(1 - ratio(a, "slam.ate_rmse_m", "dr.ate_rmse_m"), 1 - ratio(b, "slam.ate_rmse_m", "dr.ate_rmse_m"),
             lambda v: fmt(v, 2)),
        pair(ratio(a, "slam.rpe_rmse_m", "dr.rpe_rmse_m"), ratio(b, "slam.rpe_rmse_m", "dr.rpe_rmse_m"),
             lambda v: fmt(v, 2)),
        pair(change_pct(a, "cbee"), change_pct(b, "cbee"), lambda v: fmt(v, 1)) + (" (%s)" % th["cbee"]
                                                                                   if "cbee" in th else ""),
        pair(change_pct(a, "cells"), change_pct(b, "cells"), lambda v: fmt(v, 2)) + (" (%s)" % th["cells"]
                                                                                     if "cells" in th else ""),
        pair(g(a, "slam.map_to_truth_mean_m"), g(b, "slam.map_to_truth_mean_m"), fmt) +
        " (%s)" % fmt(g(a, "dr.map_to_truth_mean_m")),
        pair(g(a, "slam.nees_mean"), g(b, "slam.nees_mean"), lambda v: fmt(v, 1)),
        pair(g(a, "slam.nees_inside_95_two_sided_fraction"), g(b, "slam.nees_inside_95_two_sided_fraction"),
             lambda v: fmt(v, 2)),
        "%s, %s" % (fmt(g(a, "slam.registration_nees_mean"), 1),
                    fmt(g(a, "slam.registration_nees_inside_95_two_sided_fraction"), 2)),
        fmt(g(a, "slam.picp_better_than_guess_fraction"), 2),
        pair(cpu(out, run, bes[0]), cpu(out, run, bes[1]), lambda v: fmt(v, 2)),
    ]
    return cells, ms


GOALS = [
    ("≥ 70 % of DR's ATE removed", lambda m: m["slam.ate_rmse_m"] <= 0.3 * m["dr.ate_rmse_m"]),
    ("slam.nees_inside_95_two_sided_fraction ≥ 0.90", lambda m: m.get("slam.nees_inside_95_two_sided_fraction", 0) >= 0.9),
    ("registrations' two-sided fraction ≥ 0.90",
     lambda m: m.get("slam.registration_nees_inside_95_two_sided_fraction", 0) >= 0.9),
    ("slam.rpe_rmse_m ≤ dr.rpe_rmse_m", lambda m: m["slam.rpe_rmse_m"] <= m["dr.rpe_rmse_m"]),
    ("slam.picp_better_than_guess_fraction ≥ 0.80", lambda m: m.get("slam.picp_better_than_guess_fraction", 0) >= 0.8),
]


def main():
    if len(sys.argv) not in (2, 3, 4) or (len(sys.argv) == 3 and sys.argv[2] != "--ekf"):
        print(__doc__, file=sys.stderr)
        return 2
    out = sys.argv[1]
    single = len(sys.argv) == 3
    bes = sys.argv[2:4] if len(sys.argv) == 4 else ["ekf", "graph"]
    if single:  # each run's own figures, printed once ("a / a" folded to "a")
        bes = ["ekf", "ekf"]
        runs = sorted(d for d in os.listdir(out) if "." not in d and os.path.isfile(os.path.join(out, d, "metrics.json")))
    else:
        runs = sorted({d.rsplit(".", 1)[0] for d in os.listdir(out) if re.search(r"\.(%s)$" % "|".join(bes), d)
                       and os.path.isdir(os.path.join(out, d))})
    print("| scenario | seed | DR ATE m | ATE m %s | removed | RPE slam/dr | CBEE %% vs DR (thesis) | "
          "#Cells %% vs DR (thesis) | map-to-truth m (DR) | NEES | NEES 2-sided | reg. NEES (R) mean, 2-sided | "
          "pICP better | CPU s |" % ("ekf" if single else " / ".join(bes)))
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    met = {label: [0, 0, 0] for label, _ in GOALS}  # a, b, rows
    names = []
    for run in runs:
        cells, ms = row(out, run, bes)
        if cells is None:
            continue
        if single:
            cells = [re.sub(r"^(.*) / \1( \(|$)", r"\1\2", x) for x in cells]
        print("| " + " | ".join(cells) + " |")
        names.append(base_name(run))
        for label, ok in GOALS:
            met[label][0] += ok(ms[0])
            met[label][1] += ok(ms[1])
            met[label][2] += 1
    print("\nThe issue's goals, rows meeting each (%s):\n" % " / ".join(bes))
    print("| goal | %s | rows |" % " / ".join(bes))
    print("|---|---|---|")
    for label, _ in GOALS:
        a, b, n = met[label]
        print("| %s | %d / %d | %d |" % (label, a, b, n))
    print("\nThesis (full surveys, real data; no ATE there):\n")
    for name in sorted(set(names)):
        if name in THESIS:
            print("- %s: %s" % (name, THESIS[name]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
