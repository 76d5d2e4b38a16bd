#!/bin/bash
# Run every short reference scenario (optionally over several seeds) and print the tables beside the thesis.
# usage: tools/reference-runs.sh [--only REGEX] [BUILD_DIR] [OUT_DIR] [SEEDS...]
#   tools/reference-runs.sh build out/reference            # each scenario at its own seed
#   tools/reference-runs.sh build out/reference 1 2 3      # each scenario at seeds 1, 2 and 3
#   tools/reference-runs.sh --only 'pockmarks|cliff' build out/mb 1 2   # only the scenarios whose name matches
#                                                                      # the extended regex (grep -E)
# Writes OUT_DIR/<scenario>[_seed<N>]/ run directories (replacing earlier seatwin runs there, --overwrite; any
# other folder in the way is refused, exit 2) and OUT_DIR/tables.md. Exit status 0 even when an
# expectation fails (the tables' "Expectations by seed" say which line failed where); 2 on bad input.
set -u
only=
if [ "${1:-}" = "--only" ]; then
  [ $# -ge 2 ] || { echo "reference-runs.sh: --only needs a regex" >&2; exit 2; }
  only=$2
  shift 2
fi
build=${1:-build}
out=${2:-out/reference}
shift $(( $# < 2 ? $# : 2 ))
seeds=("$@")
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
for f in "$here"/scenarios/reference/*_short.yaml; do
  name=$(basename "$f" .yaml)
  if [ -n "$only" ] && ! echo "$name" | grep -Eq -- "$only"; then continue; fi
  if [ ${#seeds[@]} -eq 0 ]; then
    "$build/tools/seatwin" run "$f" --out "$out/$name" --overwrite --quiet > "$out/$name.log" 2>&1
    rc=$?
    echo "$name: exit $rc"
    [ $rc -eq 2 ] && exit 2
  else
    for s in "${seeds[@]}"; do
      "$build/tools/seatwin" run "$f" --seed "$s" --out "$out/${name}_seed$s" --overwrite --quiet > "$out/${name}_seed$s.log" 2>&1
      rc=$?
      echo "$name seed $s: exit $rc"
      [ $rc -eq 2 ] && exit 2
    done
  fi
done
/usr/bin/python3 "$here/tools/report/reference_tables.py" "$out" > "$out/tables.md"
echo "tables: $out/tables.md"
