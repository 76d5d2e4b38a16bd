#!/usr/bin/env bash
# Laser round trip: import the laser run's bag (its run.mcap from `seatwin run --mcap`), run `seatwin slam` on
# the dataset: the scanner's records come back byte for byte (stripes.bin: the stamps are the int64 ns of the
# header, u_px, v_px, intensity_dn float32 as recorded, the counters uint32/int32 on every point; an image
# without detection rebuilt from the description, mcap/import.h), so the per-scan clouds `seatwin slam`
# triangulates are the run's own sensors/laser_scanner/scans/ bytes (tolerance 0). (The navigation streams'
# round trip is mcap.round_trip's; `seatwin slam` on a laser-only dataset has no pings, so no DR of its own to
# compare: the run's per-image DR is seatwin run's, scenarios/laser_dead_reckoning.h.)
#   laser_round_trip.sh SEATWIN RUN_DIR WORK_DIR
set -euo pipefail
seatwin=$1 run=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
"$seatwin" import mcap "$run/run.mcap" --out "$work/dataset"
cmp "$work/dataset/sensors/laser_scanner/stripes.bin" "$run/sensors/laser_scanner/stripes.bin"
cmp "$work/dataset/calib/laser_scanner.yaml" "$run/calib/laser_scanner.yaml"
echo "stripes.bin and calib/laser_scanner.yaml byte-identical"
"$seatwin" slam "$work/dataset" --out "$work/slam_imported"
n=0
for f in "$run"/sensors/laser_scanner/scans/scan_*.ply; do
  cmp "$work/slam_imported/est/laser_scanner/scans/$(basename "$f")" "$f"
  n=$((n + 1))
done
[ "$n" -ge 2 ] || { echo "only $n scans"; exit 1; }
[ "$(ls "$work/slam_imported/est/laser_scanner/scans" | wc -l)" -eq "$n" ]
echo "$n scan clouds byte-identical to the run's"
