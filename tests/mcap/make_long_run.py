#!/usr/bin/env python3
"""A synthetic long run for the export's memory figure (docs/mcap.md "Memory"): K copies of a run's streams
back to back, copy k shifted by k * (duration + 1 s) and its ping indices by k * (last ping_index + 1).
    make_long_run.py RUN_DIR OUT_DIR K
The result is a valid run directory for `seatwin export mcap` (times increase, ping indices increase,
est/submaps.csv spans shifted with the pings); the maps, calib and scenario are copied as they are."""
import pathlib
import shutil
import struct
import sys

CSV = ["sensors/dvl/dvl.csv", "sensors/ahrs/ahrs.csv", "sensors/depth/depth.csv", "sensors/usbl/usbl.csv",
       "sensors/gps/gps.csv", "truth/velocity.csv"]
TUM = ["truth/trajectory.tum", "est/dr.tum", "est/slam.tum"]
COPY = ["calib/nominal.json", "scenario.resolved.yaml", "manifest.json", "est/dr_map.ply", "est/slam_map.ply"]


def ns(t):
    a, _, b = t.partition(".")
    return int(a) * 10**9 + int((b + "000000000")[:9]) * (1 if not a.startswith("-") else -1)


def fmt(t_ns):
    return f"{t_ns // 10**9}.{t_ns % 10**9:09d}"


def shift_lines(src, dst, k_count, period_ns, sep, header):
    lines = src.read_text().splitlines()
    head, body = (lines[:1], lines[1:]) if header else ([], lines)
    with open(dst, "w") as out:
        for line in head:
            out.write(line + "\n")
        for k in range(k_count):
            for line in body:
                t, _, rest = line.partition(sep)
                out.write(fmt(ns(t) + k * period_ns) + sep + rest + "\n")


def pings(src, dst, k_count, period_ns):
    data = src.read_bytes()
    records, pos = [], 8
    while pos < len(data):
        n = struct.unpack_from("<I", data, pos + 20)[0]
        size = 80 + 21 * n
        records.append(data[pos:pos + size])
        pos += size
    last_index = struct.unpack_from("<Q", records[-1], 8)[0]
    with open(dst, "wb") as out:
        out.write(data[:8])
        for k in range(k_count):
            for r in records:
                t, i = struct.unpack_from("<qQ", r, 0)
                out.write(struct.pack("<qQ", t + k * period_ns, i + k * (last_index + 1)) + r[16:])
    return last_index + 1


def submaps(src, dst, k_count, period_ns, index_step):
    lines = src.read_text().splitlines()
    names = lines[0].split(",")
    first, last, t_col = names.index("first_ping"), names.index("last_ping"), names.index("t_center_s")
    with open(dst, "w") as out:
        out.write(lines[0] + "\n")
        row = 0
        for k in range(k_count):
            for line in lines[1:]:
                f = line.split(",")
                f[0] = str(row)
                f[t_col] = fmt(ns(f[t_col]) + k * period_ns)
                f[first] = str(int(f[first]) + k * index_step)
                f[last] = str(int(f[last]) + k * index_step)
                out.write(",".join(f) + "\n")
                row += 1


def main(argv):
    run, out, k_count = pathlib.Path(argv[1]), pathlib.Path(argv[2]), int(argv[3])
    duration = ns(run.joinpath("truth/trajectory.tum").read_text().splitlines()[-1].split(" ")[0])
    period = duration + 10**9
    for rel in CSV + TUM + COPY + ["sensors/mbes/pings.bin", "est/submaps.csv"]:
        if run.joinpath(rel).exists():
            out.joinpath(rel).parent.mkdir(parents=True, exist_ok=True)
    for rel in CSV:
        if run.joinpath(rel).exists():
            shift_lines(run / rel, out / rel, k_count, period, ",", True)
    for rel in TUM:
        if run.joinpath(rel).exists():
            shift_lines(run / rel, out / rel, k_count, period, " ", False)
    step = pings(run / "sensors/mbes/pings.bin", out / "sensors/mbes/pings.bin", k_count, period)
    if run.joinpath("est/submaps.csv").exists():
        submaps(run / "est/submaps.csv", out / "est/submaps.csv", k_count, period, step)
    for rel in COPY:
        if run.joinpath(rel).exists():
            shutil.copy(run / rel, out / rel)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
