#!/usr/bin/python3
"""Tables of the reference scenarios beside the thesis's (Palomer, Ch.2 Table 2, Ch.7 Table 7.1, Sant Feliu #Cells).

usage: reference_tables.py OUT_DIR
OUT_DIR holds one run directory per scenario (and seed), as `tools/reference-runs.sh` makes them:
OUT_DIR/<scenario>/metrics.json or OUT_DIR/<scenario>_seed<N>/metrics.json. Prints Markdown to stdout:
each run's comparison table, then the `expect:` lines of each scenario (read from
scenarios/reference/<scenario>.yaml) checked at every run of it: the value / bound per seed ("own" = the
scenario's seed), so a line that holds at one seed only shows.

Only the standard library: runs under any python3.
"""
import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from thesis import THESIS, base_name, comparison_rows, markdown_table  # noqa: E402

SCENARIO_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenarios", "reference")

# the metrics of the "SLAM better than dead reckoning on every metric" summary
BETTER_KEYS = ("ate_rmse_m", "map_to_truth_mean_m", "cbee", "cells", "grid_std_m", "wall_thickness_m")


def parse_expectations(path):
    """The `expect:` lines of a scenario file written as flow maps, `- {metric: M, below_ratio_of: O, ratio: R}`
    (or `above: V` / `below: V`), as dicts; [] when the file is missing. Comments and other keys are skipped."""
    if not os.path.isfile(path):
        return []
    out, inside = [], False
    with open(path) as f:
        for line in f:
            if re.match(r"^expect:", line):
                inside = True
                continue
            if inside and re.match(r"^\S", line):
                inside = False
            m = re.match(r"^\s*-\s*\{(.*)\}\s*$", line) if inside else None
            if m:
                pairs = [kv.split(":", 1) for kv in m.group(1).split(",") if ":" in kv]
                out.append({k.strip(): v.strip() for k, v in pairs})
    return out


def scenario_seed(path):
    """The scenario file's `random_seed:` ("?" when it has none)."""
    with open(path) as f:
        for line in f:
            m = re.match(r"^random_seed:\s*(\d+)", line)
            if m:
                return m.group(1)
    return "?"


def check_expectation(e, m):
    """(passed, value / bound) of one expect line against a run's metrics, as scenarios::CheckExpectations does;
    value / bound < 1 passes a `below` line, > 1 an `above` line. (None, None) when a metric is missing."""
    v = m.get(e["metric"])
    if v is None:
        return None, None
    if "below_ratio_of" in e:
        o = m.get(e["below_ratio_of"])
        if o is None:
            return None, None
        bound = float(e.get("ratio", 1.0)) * o
        return v < bound, v / bound if bound else float("inf")
    if "above" in e:
        bound = float(e["above"])
        return v > bound, v / bound if bound else float("inf")
    bound = float(e["below"])
    return v < bound, v / bound if bound else float("inf")


def describe(e):
    if "below_ratio_of" in e:
        return "%s < %s × %s" % (e["metric"], e.get("ratio", "1"), e["below_ratio_of"])
    if "above" in e:
        return "%s > %s" % (e["metric"], e["above"])
    return "%s < %s" % (e["metric"], e["below"])


def expectation_tables(out, runs):
    """Per scenario: its expect lines × its runs (seeds), each cell value / bound and ✗ where it fails."""
    by_scenario = {}
    for run in runs:
        s = re.match(r"^(.*?)(?:_seed(\d+))?$", run)
        by_scenario.setdefault(s.group(1), []).append((s.group(2) or "own", run))
    lines = ["## Expectations by seed\n", "Cells: value / bound (a `below` line holds under 1, an `above` line "
             "over 1); ✗ marks a failure, – a missing metric.\n"]
    for name, seeds in sorted(by_scenario.items()):
        path = os.path.join(SCENARIO_DIR, name + ".yaml")
        expect = parse_expectations(path)
        if not expect:
            continue
        own = scenario_seed(path)
        metrics = {}
        for seed, run in seeds:
            with open(os.path.join(out, run, "metrics.json")) as f:
                metrics[seed] = json.load(f)
        lines.append("### " + name + "\n")
        lines.append("| line | " + " | ".join("seed " + (s if s != "own" else "%s (own)" % own) for s, _ in seeds) +
                     " | fails |")
        lines.append("|---|" + "---|" * (len(seeds) + 1))
        for e in expect:
            cells, fails = [], 0
            for seed, _ in seeds:
                ok, r = check_expectation(e, metrics[seed])
                cells.append("–" if r is None else ("%.3f" % r) + ("" if ok else " ✗"))
                fails += 0 if ok else 1
            lines.append("| %s | %s | %d |" % (describe(e), " | ".join(cells), fails))
        lines.append("")
    return "\n".join(lines)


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
    print("Percentages: change against dead reckoning (negative = better). Truth-posed floor: the same soundings "
          "placed with the true poses and mounts; excess removed = (DR − SLAM) / (DR − floor), n/a where DR is "
          "within 5 % of the floor. NEES: d = 6, consistent 95 % inside (docs/metrics.md).\n")
    wins = {}
    for run in runs:
        with open(os.path.join(out, run, "metrics.json")) as f:
            m = json.load(f)
        print("## " + run + "\n")
        print(markdown_table(comparison_rows(m, run)))
        acc = m.get("slam.registrations_accepted")
        att = m.get("slam.registrations_attempted")
        extra = []
        if att is not None:
            extra.append("registrations accepted %d/%d" % (acc or 0, att))
        if "slam.picp_error_mean_m" in m:
            extra.append("accepted pICP error %.3f m vs its guess %.3f m" %
                         (m["slam.picp_error_mean_m"], m.get("slam.picp_guess_error_mean_m", float("nan"))))
        if "slam.picp_better_than_guess_fraction" in m:
            extra.append("pICP better than its guess in %.0f %% of %d tested" %
                         (100 * m["slam.picp_better_than_guess_fraction"], m.get("slam.picp_tested", 0)))
        if "slam.picp_nees_mean" in m:
            extra.append("pICP NEES mean %.3g [%.2f, %.2f], %.0f %% inside (two-sided)" %
                         (m["slam.picp_nees_mean"], m["slam.picp_nees_mean_lo95"], m["slam.picp_nees_mean_hi95"],
                          100 * m["slam.picp_nees_inside_95_two_sided_fraction"]))
        if extra:
            print("\n" + "; ".join(extra) + ".")
        thesis = THESIS.get(base_name(run))
        if thesis:
            print("\nThesis: " + thesis + ".")
        print()
        # slam better than dr on every metric it has?
        keys = [k for k in BETTER_KEYS if m.get("dr." + k) is not None and m.get("slam." + k) is not None]
        better = all(m["slam." + k] < m["dr." + k] for k in keys)
        wins.setdefault(base_name(run), []).append(better)
    print("## SLAM better than dead reckoning on every metric\n")
    print("| scenario | runs | all better |")
    print("|---|---|---|")
    for name, w in wins.items():
        print("| %s | %d | %d |" % (name, len(w), sum(w)))
    print()
    print(expectation_tables(out, runs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
