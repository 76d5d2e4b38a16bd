#!/usr/bin/python3
"""docs/img/slam_diagnosis.png: (a) per registration, pICP's error against the true relative pose beside
its own 1σ in the best-constrained direction; (b) the SLAM submap poses' e²/σ² per axis (1 = consistent).
usage: tests/slam/slam_diagnosis_figure.py OUT.png RUN_DIR [RUN_DIR...]   (runs of `seatwin run`)"""
import sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
sys.path.insert(0, __file__.rsplit("/", 1)[0])
import slam_diagnosis as D

out, runs = sys.argv[1], sys.argv[2:]
res = [D.analyse(r) for r in runs]
fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
for o in res:
    rows = o["registrations"]
    name = o["run"].rstrip("/").split("/")[-1].replace("_short", "")
    nees = np.array([r["nees"] for r in rows]); dof = np.array([r["dof"] for r in rows])
    ax[0].hist(np.log10(nees / dof), bins=15, alpha=0.5, label=name)
ax[0].axvline(0, color="k", lw=1)
ax[0].set_xlabel("log10(registration NEES / dof), pICP's own covariance (0 = consistent)")
ax[0].set_ylabel("registrations")
ax[0].legend(fontsize=7)
axes = ["x", "y", "z", "roll", "pitch", "yaw"]
w = 0.8 / max(len(res), 1)
for k, o in enumerate(res):
    v = [o["slam.z2_mean_by_axis"][a] for a in axes]
    ax[1].bar(np.arange(6) + k * w, v, w, label=o["run"].rstrip("/").split("/")[-1].replace("_short", ""))
ax[1].set_xticks(np.arange(6) + 0.4 - w / 2)
ax[1].set_xticklabels(axes)
ax[1].set_yscale("log")
ax[1].axhline(1, color="k", lw=1)
ax[1].set_ylabel("SLAM submap pose: mean e²/σ² per axis")
ax[1].legend(fontsize=7)
fig.tight_layout()
fig.savefig(out, dpi=110)
