#!/bin/bash
# Run every short reference scenario (optionally over several seeds) and print the tables beside the thesis.
# usage: tools/reference-runs.sh [--only REGEX] [--full] [BUILD_DIR] [OUT_DIR] [SEEDS...]
#   tools/reference-runs.sh build out/reference            # each scenario at its own seed
#   tools/reference-runs.sh build out/reference 1 2 3      # each scenario at seeds 1, 2 and 3
#   tools/reference-runs.sh --only 'pockmarks|cliff' build out/mb 1 2   # only the scenarios whose name matches
#                                                                      # the extended regex (grep -E)
#   tools/reference-runs.sh --full build out/reference 1 2 # also the full scenarios of FULL_SCENARIOS below (long:
#                                                          # minutes each; not in CI), --only applies to them too
# Writes OUT_DIR/<scenario>[_seed<N>]/ run directories (replacing earlier seatwin runs there, --overwrite; any
# other folder in the way is refused, exit 2) and OUT_DIR/tables.md. Exit status 0 even when an
# expectation fails (the tables' "Expectations by seed" say which line failed where); 2 on bad input.
set -u
# the full (long) reference scenarios, and the unknown = occupied variant, run with --full besides every *_short.yaml
FULL_SCENARIOS=(manipulator_unknown_obstacles manipulator_unknown_obstacles_occupied)
only=
full=0
while [ $# -gt 0 ]; do
  case "$1" in
    --only)
      [ $# -ge 2 ] || { echo "reference-runs.sh: --only needs a regex" >&2; exit 2; }
      only=$2
      shift 2 ;;
    --full) full=1; shift ;;
    *) break ;;
  esac
done
build=${1:-build}
out=${2:-out/reference}
shift $(( $# < 2 ? $# : 2 ))
seeds=("$@")
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
files=("$here"/scenarios/reference/*_short.yaml)
if [ $full -eq 1 ]; then
  for n in "${FULL_SCENARIOS[@]}"; do
    [ -f "$here/scenarios/reference/$n.yaml" ] || { echo "reference-runs.sh: no scenario $n" >&2; exit 2; }
    files+=("$here/scenarios/reference/$n.yaml")
  done
fi
for f in "${files[@]}"; do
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
