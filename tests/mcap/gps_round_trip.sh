#!/usr/bin/env bash
# /gps export → import: the all-sensors run exported about a geodetic origin (Oslo), imported with the export's
# topic map (which records the origin) and again with seatwin's default map and --geodetic-origin: both
# gps.csv equal the run's row for row (times and validity exactly, positions within 1 µm). (That another
# origin moves the positions: the unit test McapGps.ExportThenImportGivesGpsCsvBack.)
#   gps_round_trip.sh SEATWIN RUN_DIR WORK_DIR
set -euo pipefail
seatwin=$1 run=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
"$seatwin" export mcap "$run" --out "$work/gps.mcap" --geodetic-origin 59.91,10.75,20 > /dev/null
"$seatwin" import mcap "$work/gps.mcap" --config "$work/gps.topics.yaml" --out "$work/by_map" > /dev/null
"$seatwin" import mcap "$work/gps.mcap" --geodetic-origin 59.91,10.75,20 --out "$work/by_option" > /dev/null
python3 - "$run/sensors/gps/gps.csv" "$work" <<'PY'
import csv, sys
def rows(p):
    return list(csv.DictReader(open(p)))
want = rows(sys.argv[1])
assert len(want) > 0 and any(r["valid"] == "1" for r in want) and any(r["valid"] == "0" for r in want), "fixes and dropouts"
def worst(got):
    assert len(got) == len(want), f"{len(got)} rows for {len(want)}"
    w = 0.0
    for a, b in zip(got, want):
        assert a["t_s"] == b["t_s"] and a["valid"] == b["valid"], (a, b)
        w = max(w, abs(float(a["x_W_m"]) - float(b["x_W_m"])), abs(float(a["y_W_m"]) - float(b["y_W_m"])))
    return w
for name in ("by_map", "by_option"):
    w = worst(rows(f"{sys.argv[2]}/{name}/sensors/gps/gps.csv"))
    print(f"{name}: {len(want)} rows, largest position difference {w:.3g} m")
    assert w < 1e-6, name
PY
