#!/usr/bin/env python3
"""Copies a run directory and, when it has stripes.bin but no per-scan clouds yet, writes them in the layout of
docs/dataset.md ("laser scan clouds"): one binary little-endian PLY per scan, sensors/laser_scanner/scans/
scan_NNNNNN.ply, float x y z u_px v_px intensity_dn cov_xx cov_xy cov_xz cov_yy cov_yz cov_zz, int image step;
one row per detected pixel of the scan's images in record order, every 7th left out (a ray that misses the
cone), the last scan without any row. The geometry is made up (a pinhole ray to z = 2 m): the export and the
validator carry the columns through, they do not triangulate.
  make_laser_scans.py RUN_DIR OUT_DIR"""
import os
import shutil
import struct
import sys


def stripes(path):
    b = open(path, "rb").read()
    assert b[:8] == b"SWLSTR1\0", "stripes.bin magic"
    at, out = 8, []
    while at < len(b):
        t, image, scan, step, n = struct.unpack_from("<qQIiI", b, at)
        f = struct.unpack_from("<%df" % (3 * n), b, at + 28)
        out.append((image, scan, step, list(zip(f[:n], f[n:2 * n], f[2 * n:]))))
        at += 28 + 12 * n
    return out


def write_scan(path, rows):
    floats = ["x", "y", "z", "u_px", "v_px", "intensity_dn", "cov_xx", "cov_xy", "cov_xz", "cov_yy", "cov_yz",
              "cov_zz"]
    header = "ply\nformat binary_little_endian 1.0\nelement vertex %d\n" % len(rows)
    header += "".join("property float %s\n" % n for n in floats) + "property int image\nproperty int step\n"
    body = b"".join(struct.pack("<12f2i", *r) for r in rows)
    open(path, "wb").write((header + "end_header\n").encode() + body)


def main(run_dir, out_dir):
    if os.path.exists(out_dir):
        shutil.rmtree(out_dir)
    shutil.copytree(run_dir, out_dir)
    scans_dir = os.path.join(out_dir, "sensors/laser_scanner/scans")
    if os.path.isdir(scans_dir) and any(f.startswith("scan_") for f in os.listdir(scans_dir)):
        return  # (the run wrote its own)
    os.makedirs(scans_dir, exist_ok=True)
    by_scan = {}
    for image, scan, step, pixels in stripes(os.path.join(out_dir, "sensors/laser_scanner/stripes.bin")):
        rows = by_scan.setdefault(scan, [])
        for k, (u, v, dn) in enumerate(pixels):
            if (len(rows) + k) % 7 == 6:
                continue
            z = 2.0
            rows.append((z * (u - 320) / 800, z * (v - 240) / 800, z, u, v, dn, 1e-4, 1e-6, 2e-6, 1e-4, 3e-6, 4e-4,
                         image, step))
    last = max(by_scan)
    for scan, rows in by_scan.items():
        write_scan(os.path.join(scans_dir, "scan_%06d.ply" % scan), [] if scan == last else rows)


if __name__ == "__main__":
    main(*sys.argv[1:3])
