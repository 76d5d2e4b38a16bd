#!/usr/bin/python3
"""The ATE floor a constant heading error sets for any estimator that takes its absolute heading from the AHRS and
its relative poses from registrations (scan-to-scan registrations see the relative poses, not a rotation common to
them all): the truth trajectory rotated about its first pose by the DR's mean heading error over the run (est/dr.tum
against truth/trajectory.tum), its start moved to the DR's first position. Prints, per run: the mean and spread of
the DR's heading error, the floor's ATE (RMSE of the position, m) and the ATEs of est/dr.tum and est/slam.tum.
usage: tests/slam/heading_floor.py RUN_DIR [RUN_DIR...]   (docs/laser_slam.md, "The heading floor")"""
import sys, numpy as np


def tum(p):
    return np.loadtxt(p, comments='#')


def yaw(q):  # ZYX yaw of quaternions (x, y, z, w)
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def at(t, T):  # truth positions and yaw at times t (linear, yaw unwrapped)
    p = np.stack([np.interp(t, T[:, 0], T[:, k]) for k in (1, 2, 3)], 1)
    return p, np.interp(t, T[:, 0], np.unwrap(yaw(T[:, 4:8])))


def rmse(e):
    return float(np.sqrt((e ** 2).sum(1).mean()))


print('run  heading_err_mean_deg  heading_err_std_deg  floor_ate_m  dr_ate_m  slam_ate_m')
for run in sys.argv[1:]:
    T = tum(run + '/truth/trajectory.tum')
    D = tum(run + '/est/dr.tum')
    D = D[(D[:, 0] >= T[0, 0]) & (D[:, 0] <= T[-1, 0])]
    p_true, yaw_true = at(D[:, 0], T)
    dyaw = np.unwrap(yaw(D[:, 4:8])) - yaw_true
    dyaw = (dyaw + np.pi) % (2 * np.pi) - np.pi
    b = dyaw.mean()
    c, s = np.cos(b), np.sin(b)
    d = p_true - p_true[0]
    floor = D[0, 1:4] + np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1], d[:, 2]], 1)
    ate = {}
    for name in ('dr', 'slam'):
        try:
            E = tum(run + '/est/%s.tum' % name)
        except OSError:
            ate[name] = float('nan')
            continue
        E = E[(E[:, 0] >= T[0, 0]) & (E[:, 0] <= T[-1, 0])]
        ate[name] = rmse(E[:, 1:4] - at(E[:, 0], T)[0])
    print('%s  %.3f  %.3f  %.4f  %.4f  %.4f' % (run, np.degrees(b), np.degrees(dyaw.std()), rmse(floor - p_true),
                                             ate['dr'], ate['slam']))
