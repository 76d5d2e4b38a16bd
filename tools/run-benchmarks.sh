#!/usr/bin/env bash
# Runs every seatwin benchmark (seatwin-bench, built next to seatwin in BUILD/tools) and stores the JSON
# results under out/bench/ (used by `make bench`).
set -uo pipefail
build=${1:-build-bench}
out=out/bench
mkdir -p "$out"
for b in rays mbes laser picp vehicle; do
  echo "== seatwin-bench $b"
  if "$build/tools/seatwin-bench" "$b" --json >"$out/$b.json"; then cat "$out/$b.json"; else echo "(bench $b failed)"; fi
done
# Google Benchmark / Open3D comparison targets, when built
for exe in "$build"/bench/*; do
  [ -f "$exe" ] && [ -x "$exe" ] || continue
  echo "== $exe"
  "$exe" --benchmark_out_format=json --benchmark_out="$out/$(basename "$exe").json" || true
done
