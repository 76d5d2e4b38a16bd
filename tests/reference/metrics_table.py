#!/usr/bin/python3
"""The reference scenarios' headline metrics across code versions: make the table, or check runs against it.

The identity policy (tests/reference/README.md): outputs are byte-identical across thread counts and runs of one
binary; across code versions the short reference scenarios' headline metrics stay within a stated tolerance of
this committed table (1 % at each scenario's own seed; 3 % for the median over seeds 1-3 where a chi-square gate
decision flipped).

  metrics_table.py make RUNS_DIR > metrics_table.json   # RUNS_DIR/<scenario>[_seed<N>]/metrics.json
  metrics_table.py check TABLE RUNS_DIR [--tol 0.01] [--seed-tol 0.03] [--scenario NAME ...]

`check` compares every scenario of TABLE found in RUNS_DIR (its own-seed run in RUNS_DIR/<scenario>/, and
the seed medians when RUNS_DIR/<scenario>_seed<N>/ exist); it fails (exit 1) on a metric outside tolerance,
and when a named --scenario has no run.
"""
import json
import pathlib
import statistics
import sys

ESTIMATORS = ("dr", "slam", "usbl")
METRICS = ("ate_rmse_m", "cbee", "cells", "map_to_truth_mean_m")
SEEDS = (1, 2, 3)


def headline(metrics_json: pathlib.Path) -> dict:
    m = json.loads(metrics_json.read_text())
    return {f"{e}.{k}": m[f"{e}.{k}"] for e in ESTIMATORS for k in METRICS if f"{e}.{k}" in m}


def make(runs: pathlib.Path) -> dict:
    table = {}
    for run in sorted(p for p in runs.iterdir() if (p / "metrics.json").exists() and "_seed" not in p.name):
        entry = {"own_seed": headline(run / "metrics.json")}
        per_seed = [runs / f"{run.name}_seed{s}" / "metrics.json" for s in SEEDS]
        if all(p.exists() for p in per_seed):
            rows = [headline(p) for p in per_seed]
            entry["median_seeds_1_3"] = {k: statistics.median(r[k] for r in rows if k in r)
                                         for k in rows[0]}
        table[run.name] = entry
    return table


def rel_diff(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-12)


def check(table: dict, runs: pathlib.Path, tol: float, seed_tol: float, required: list) -> int:
    bad, checked = [], 0
    for name, entry in sorted(table.items()):
        own = runs / name / "metrics.json"
        if not own.exists():
            if name in required:
                bad.append(f"{name}: no run at {own}")
            continue
        now = headline(own)
        for k, ref in entry["own_seed"].items():
            checked += 1
            if k not in now:
                bad.append(f"{name}: {k} missing (reference {ref})")
            elif rel_diff(now[k], ref) > tol:
                bad.append(f"{name}: {k} = {now[k]:.6g}, reference {ref:.6g} ({100 * rel_diff(now[k], ref):.2f} % > "
                           f"{100 * tol:g} %)")
        per_seed = [runs / f"{name}_seed{s}" / "metrics.json" for s in SEEDS]
        if "median_seeds_1_3" in entry and all(p.exists() for p in per_seed):
            rows = [headline(p) for p in per_seed]
            for k, ref in entry["median_seeds_1_3"].items():
                checked += 1
                med = statistics.median(r[k] for r in rows if k in r)
                if rel_diff(med, ref) > seed_tol:
                    bad.append(f"{name}: median over seeds 1-3 of {k} = {med:.6g}, reference {ref:.6g}")
    for b in bad:
        print(b)
    print(f"metrics_table: {checked} figures checked, {len(bad)} outside tolerance")
    return 1 if bad or checked == 0 else 0


def main(argv: list) -> int:
    if len(argv) >= 2 and argv[0] == "make":
        print(json.dumps(make(pathlib.Path(argv[1])), indent=1, sort_keys=True))
        return 0
    if len(argv) >= 3 and argv[0] == "check":
        table = json.loads(pathlib.Path(argv[1]).read_text())
        tol, seed_tol, required = 0.01, 0.03, []
        rest = argv[3:]
        while rest:
            flag, value, rest = rest[0], rest[1], rest[2:]
            if flag == "--tol":
                tol = float(value)
            elif flag == "--seed-tol":
                seed_tol = float(value)
            elif flag == "--scenario":
                required.append(value)
            else:
                print(f"metrics_table: unknown option {flag}")
                return 2
        return check(table, pathlib.Path(argv[2]), tol, seed_tol, required)
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
