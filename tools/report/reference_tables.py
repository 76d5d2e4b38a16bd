#!/usr/bin/python3
"""Tables of the reference scenarios beside the thesis's (Palomer, Ch.2 Table 2, Ch.7 Table 7.1, Sant Feliu #Cells).

usage: reference_tables.py OUT_DIR
OUT_DIR holds one run directory per scenario (and seed), as `tools/reference-runs.sh` makes them:
OUT_DIR/<scenario>/metrics.json or OUT_DIR/<scenario>_seed<N>/metrics.json. Prints Markdown to stdout.

Only the standard library: runs under any python3.
"""
import json
import os
import re
import sys

# the thesis's numbers (real datasets; no ground truth, so no ATE there)
THESIS = {
    "pockmarks_survey": "Tasmania (Table 2): CBEE mean 0.3988 → 0.3223 (−19.2 %), #Cells −2.17 %",
    "harbour_pantilt": "Sant Feliu (§7.1.2): #Cells DR 34559, SLAM 32570 (−5.76 %), USBL 32057 (−7.24 %); "
                       "DR wall twice, 1.33 m apart; SLAM once",
    "cliff_survey": "Porto Pim exp. 1 (Table 7.1): CBEE −14.29 % (USBL −29.33 %), #Cells −3.56 % (USBL −2.74 %)",
    "rock_orbits": "Porto Pim exp. 3 (Table 7.1): CBEE −8.51 % (USBL −4.50 %), #Cells −4.59 % (USBL −1.94 %)",
    "lava_tongue_rollbias": "Santorini (§7.1.3): depth std mean 0.247 → 0.244 m (−1.2 %): roll miscalibration, "
                            "SLAM cannot remove it",
    "lava_tongue_control": "(no thesis counterpart: the Santorini-like run without the roll bias)",
}

COLUMNS = [
    ("ATE m", "ate_rmse_m", "{:.3f}"),
    ("map→truth mean m", "map_to_truth_mean_m", "{:.4f}"),
    ("CBEE m", "cbee", "{:.3f}"),
    ("#Cells", "cells", "{:.0f}"),
    ("depth std m", "grid_std_m", "{:.4f}"),
    ("wall m", "wall_thickness_m", "{:.2f}"),
]


def change(dr, other):
    if dr is None or other is None or dr == 0:
        return ""
    return " ({:+.1f} %)".format(100.0 * (other - dr) / dr)


def cell(m, est, key, fmt):
    v = m.get(est + "." + key)
    if v is None:
        return "–"
    s = fmt.format(v)
    if est != "dr":
        s += change(m.get("dr." + key), v)
    return s


def base_name(run):
    n = re.sub(r"_seed\d+$", "", run)
    return re.sub(r"_short$", "", n)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = sys.argv[1]
    runs = sorted(d for d in os.listdir(out) if os.path.isfile(os.path.join(out, d, "metrics.json")))
    if not runs:
        print("no run directories with metrics.json in " + out, file=sys.stderr)
        return 2
    print("# Reference scenarios against truth, beside the thesis\n")
    print("Percentages: change against dead reckoning (negative = better). `wall`: apparent thickness of the "
          "quay wall in the map (docs/metrics.md).\n")
    wins = {}
    for run in runs:
        with open(os.path.join(out, run, "metrics.json")) as f:
            m = json.load(f)
        print("## " + run + "\n")
        print("| | " + " | ".join(c[0] for c in COLUMNS) + " |")
        print("|---|" + "---|" * len(COLUMNS))
        for est in ("dr", "slam", "usbl"):
            if not any(("%s.%s" % (est, c[1])) in m for c in COLUMNS):
                continue
            print("| " + est + " | " + " | ".join(cell(m, est, c[1], c[2]) for c in COLUMNS) + " |")
        acc = m.get("slam.registrations_accepted")
        att = m.get("slam.registrations_attempted")
        extra = []
        if att is not None:
            extra.append("registrations accepted %d/%d" % (acc or 0, att))
        if "slam.picp_error_mean_m" in m:
            extra.append("accepted pICP error %.3f m vs its guess %.3f m" %
                         (m["slam.picp_error_mean_m"], m.get("slam.picp_guess_error_mean_m", float("nan"))))
        if "slam.nees_mean" in m:
            extra.append("submap NEES mean %.1f (χ²₆ 95 %%: < 12.6)" % m["slam.nees_mean"])
        if extra:
            print("\n" + "; ".join(extra) + ".")
        thesis = THESIS.get(base_name(run))
        if thesis:
            print("\nThesis: " + thesis + ".")
        print()
        # slam better than dr on every metric it has?
        keys = [c[1] for c in COLUMNS if ("dr." + c[1]) in m and ("slam." + c[1]) in m]
        better = all(m["slam." + k] < m["dr." + k] for k in keys)
        wins.setdefault(base_name(run), []).append(better)
    print("## SLAM better than dead reckoning on every metric\n")
    print("| scenario | runs | all better |")
    print("|---|---|---|")
    for name, w in wins.items():
        print("| %s | %d | %d |" % (name, len(w), sum(w)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
