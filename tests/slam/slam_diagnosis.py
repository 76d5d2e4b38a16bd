#!/usr/bin/python3
"""Where a run's SLAM error comes from (docs/slam.md "Diagnosis"): reads a `seatwin run` directory (est/,
truth/trajectory.tum) and prints, per registration, the pICP error against the true relative pose beside
its own covariance, and per submap the DR / SLAM pose errors beside their covariances, split by direction.
usage: tests/slam/slam_diagnosis.py RUN_DIR [RUN_DIR...] [--json]"""
import csv, json, math, sys
import numpy as np


def rpy_to_R(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def R_to_rpy(R):
    return np.array([math.atan2(R[2, 1], R[2, 2]), -math.asin(max(-1, min(1, R[2, 0]))), math.atan2(R[1, 0], R[0, 0])])


def quat_to_R(qx, qy, qz, qw):
    return np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                     [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                     [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def tail_to_tail(a, b):
    Ra, Rb = rpy_to_R(*a[3:]), rpy_to_R(*b[3:])
    return np.concatenate([Ra.T @ (b[:3] - a[:3]), R_to_rpy(Ra.T @ Rb)])


def diff(a, b):
    d = np.array(a, float) - np.array(b, float)
    d[3:] = [wrap(v) for v in d[3:]]
    return d


def upper(row, prefix):
    P = np.zeros((6, 6))
    for i in range(6):
        for j in range(i, 6):
            P[i, j] = P[j, i] = float(row[f"{prefix}{i}{j}"])
    return P


def truth_at(tum, t):
    k = int(np.searchsorted(tum[:, 0], t))
    k = min(max(k, 0), len(tum) - 1)
    r = tum[k]
    return np.concatenate([r[1:4], R_to_rpy(quat_to_R(*r[4:8]))])


def analyse(run):
    tum = np.loadtxt(f"{run}/truth/trajectory.tum")
    subs = list(csv.DictReader(open(f"{run}/est/submaps.csv")))
    X_true = [truth_at(tum, float(s["t_center_s"])) for s in subs]
    names = ["x", "y", "z", "roll", "pitch", "yaw"]
    dr = [np.array([float(s[f"{n}_dr_{u}"]) for n, u in zip(names, ["m"] * 3 + ["rad"] * 3)]) for s in subs]
    sl = [np.array([float(s[f"{n}_{u}"]) for n, u in zip(names, ["m"] * 3 + ["rad"] * 3)]) for s in subs]
    out = {"run": run}
    # per-submap errors, whitened per direction
    for tag, X, pre in (("dr", dr, "P_dr"), ("slam", sl, "P")):
        z2 = []
        nees = []
        for s, x, xt in zip(subs, X, X_true):
            e, P = diff(x, xt), upper(s, pre)
            z2.append(e ** 2 / np.diag(P))
            nees.append(float(e @ np.linalg.solve(P, e)))
        z2 = np.array(z2)
        out[f"{tag}.nees_mean"] = float(np.mean(nees))
        out[f"{tag}.z2_mean_by_axis"] = dict(zip(names, np.mean(z2, axis=0).round(2).tolist()))
    # per-registration: q̂ and q0 against the true relative pose; pICP σ per direction
    regs = [r for r in csv.DictReader(open(f"{run}/est/registrations.csv")) if r["outcome"] in ("accepted", "gated")]
    rows = []
    for r in regs:
        i, n = int(r["ref_index"]), int(r["new_index"])
        qt = tail_to_tail(X_true[i], X_true[n])
        q = np.array([float(r[f"q_{a}_{u}"]) for a, u in zip(names, ["m"] * 3 + ["rad"] * 3)])
        q0 = np.array([float(r[f"q0_{a}_{u}"]) for a, u in zip(names, ["m"] * 3 + ["rad"] * 3)])
        P = upper(r, "P_q")
        d = int(r["dof"])
        U = np.array([[float(r[f"U{a}{b}"]) for b in range(6)] for a in range(d)])
        e, e0 = diff(q, qt), diff(q0, qt)
        ue = U @ e
        S = U @ P @ U.T
        nees = float(ue @ np.linalg.solve(S, ue))
        # error in the constrained rows against the guess's error in the same rows
        rows.append(dict(new=n, ref=i, acc=int(r["accepted"]), dof=d, nis=float(r["nis"]), gate=float(r["gate"]),
                         err_m=float(np.linalg.norm(e[:3])), err_xy_m=float(np.linalg.norm(e[:2])),
                         guess_xy_m=float(np.linalg.norm(e0[:2])), err_yaw_deg=math.degrees(e[5]),
                         guess_yaw_deg=math.degrees(e0[5]), sigma_xy_m=float(math.sqrt(P[0, 0] + P[1, 1])),
                         nees=nees, u_err_m=float(np.linalg.norm(ue)), u_guess_m=float(np.linalg.norm(U @ e0)),
                         gap=n - i))
    out["registrations"] = rows
    if rows:
        a = lambda k: np.array([x[k] for x in rows])
        out["reg.n"] = len(rows)
        out["reg.err_xy_rms_m"] = float(np.sqrt(np.mean(a("err_xy_m") ** 2)))
        out["reg.guess_xy_rms_m"] = float(np.sqrt(np.mean(a("guess_xy_m") ** 2)))
        out["reg.sigma_xy_rms_m"] = float(np.sqrt(np.mean(a("sigma_xy_m") ** 2)))
        out["reg.nees_mean"] = float(np.mean(a("nees")))
        out["reg.nees_per_dof_median"] = float(np.median(a("nees") / a("dof")))
        out["reg.better_xy_fraction"] = float(np.mean(a("err_xy_m") < a("guess_xy_m")))
        out["reg.err_yaw_rms_deg"] = float(np.sqrt(np.mean(a("err_yaw_deg") ** 2)))
        out["reg.guess_yaw_rms_deg"] = float(np.sqrt(np.mean(a("guess_yaw_deg") ** 2)))
    return out


if __name__ == "__main__":
    js = "--json" in sys.argv
    res = [analyse(r) for r in sys.argv[1:] if r != "--json"]
    if js:
        print(json.dumps(res, indent=1))
    else:
        for o in res:
            print(o["run"])
            for k, v in o.items():
                if k not in ("run", "registrations"):
                    print(f"  {k}: {v}")
