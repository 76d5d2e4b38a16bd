#!/usr/bin/env python3
"""EKF vs pose graph per scenario and seed (docs/slam.md "EKF and pose graph"): RUNS/NAME_sN_{ekf,graph}.b2/metrics.json
and their .b2.time (user CPU s of seatwin slam). Usage: slam_backend_table.py RUNS"""
import json, os, sys, re
R = sys.argv[1] if len(sys.argv) > 1 else 'runs'
names = ['pockmarks_survey_short', 'cliff_survey_short', 'harbour_pantilt_short', 'rock_orbits_short',
         'lava_tongue_rollbias_short', 'lava_tongue_control_short']
def load(n, s, be):
    p = f'{R}/{n}_s{s}_{be}.b2/metrics.json'
    return json.load(open(p)) if os.path.exists(p) else None
def cpu(n, s, be):
    p = f'{R}/{n}_s{s}_{be}.b2.time'
    try: return float(open(p).read().split()[0])
    except Exception: return float('nan')
def f(v, d=3):
    if v is None: return '–'
    if isinstance(v, float) and v != v: return '–'
    if abs(v) >= 100: return f'{v:.0f}'
    return f'{v:.{d}f}'
print('| scenario | seed | DR ATE m | ATE m ekf / graph | removed ekf / graph | RPE slam/dr ekf / graph | map-to-truth m ekf / graph (DR) | NEES ekf / graph | NEES 2-sided ekf / graph | reg. NEES (R) mean, 2-sided | CPU s ekf / graph |')
print('|---|---|---|---|---|---|---|---|---|---|---|')
for n in names:
    for s in [7, 1, 2, 3]:
        e, g = load(n, s, 'ekf'), load(n, s, 'graph')
        if not e or not g: continue
        G = lambda m, k: m.get(k)
        dr = e['dr.ate_rmse_m']
        row = [n, str(s), f(dr),
               f"{f(e['slam.ate_rmse_m'])} / {f(g['slam.ate_rmse_m'])}",
               f"{f(1-e['slam.ate_rmse_m']/dr,2)} / {f(1-g['slam.ate_rmse_m']/dr,2)}",
               f"{f(e['slam.rpe_rmse_m']/e['dr.rpe_rmse_m'],2)} / {f(g['slam.rpe_rmse_m']/g['dr.rpe_rmse_m'],2)}",
               f"{f(G(e,'slam.map_to_truth_mean_m'))} / {f(G(g,'slam.map_to_truth_mean_m'))} ({f(G(e,'dr.map_to_truth_mean_m'))})",
               f"{f(G(e,'slam.nees_mean'),1)} / {f(G(g,'slam.nees_mean'),1)}",
               f"{f(G(e,'slam.nees_inside_95_two_sided_fraction'),2)} / {f(G(g,'slam.nees_inside_95_two_sided_fraction'),2)}",
               f"{f(G(e,'slam.registration_nees_mean'),1)}, {f(G(e,'slam.registration_nees_inside_95_two_sided_fraction'),2)}",
               f"{f(cpu(n,s,'ekf'),2)} / {f(cpu(n,s,'graph'),2)}"]
        print('| ' + ' | '.join(row) + ' |')
