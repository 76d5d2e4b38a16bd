#!/usr/bin/env bash
# Round trip: import the run's bag (lz4 chunks), run `seatwin slam` on it; the DR trajectory must be
# byte-identical and the SLAM positions within 1 cm of `seatwin slam` on the run itself, which writes the
# run's own est/dr.tum and est/slam.tum byte for byte (tests/integration/cli_test.cpp, all_sensors_test.cpp).
#   round_trip.sh SEATWIN RUN_DIR BAG WORK_DIR
set -euo pipefail
seatwin=$1 run=$2 bag=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
"$seatwin" import mcap "$bag" --out "$work/dataset"
"$seatwin" slam "$work/dataset" --out "$work/slam_imported"
mkdir -p "$work/slam_original" && cp -r "$run/est" "$work/slam_original/est"
cmp "$work/slam_imported/est/dr.tum" "$work/slam_original/est/dr.tum"
echo "dr.tum byte-identical"
/usr/bin/python3 - "$work/slam_imported/est/slam.tum" "$work/slam_original/est/slam.tum" <<'PY'
import sys
a = [list(map(float, l.split())) for l in open(sys.argv[1])]
b = [list(map(float, l.split())) for l in open(sys.argv[2])]
assert len(a) == len(b) > 0, (len(a), len(b))
worst = max(sum((x - y) ** 2 for x, y in zip(ra[1:4], rb[1:4])) ** 0.5 for ra, rb in zip(a, b))
assert all(ra[0] == rb[0] for ra, rb in zip(a, b)), "time stamps differ"
print(f"slam.tum: {len(a)} poses, largest position difference {worst:.3g} m")
sys.exit(0 if worst <= 0.01 else 1)
PY
