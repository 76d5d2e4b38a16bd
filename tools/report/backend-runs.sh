#!/bin/bash
# The SLAM back ends side by side on runs already made (docs/slam.md "EKF and pose graph"): for each finished run
# directory RUN under OUT_DIR (as tools/reference-runs.sh makes them), a copy RUN.<backend> per back end with
# `slam.backend` (and the extra keys) set in its scenario.resolved.yaml, `seatwin slam` on it (its est/ written
# to a scratch directory, then copied into the copy), `seatwin eval` on the copy; RUN.<backend>.time holds the
# user CPU seconds of `seatwin slam`. Then tools/report/backend_tables.py OUT_DIR > OUT_DIR/backends.md.
# usage: tools/report/backend-runs.sh [--only REGEX] BUILD_DIR OUT_DIR
#   BACKENDS="ekf graph" (default; BACKENDS=graph alone: the EKF column is then the run itself) or e.g. BACKENDS="graph_rb" (graph + estimate_roll_bias)
# The copies share sensors/ and truth/ with RUN by hard links (neither command writes there); every other file
# is a real copy. Copies already made (RUN.<backend>/metrics.json present) are kept. Never touches RUN itself.
set -u
only=
if [ "${1:-}" = "--only" ]; then
  only=$2
  shift 2
fi
build=${1:?usage: backend-runs.sh [--only REGEX] BUILD_DIR OUT_DIR}
out=${2:?usage: backend-runs.sh [--only REGEX] BUILD_DIR OUT_DIR}
here=$(cd "$(dirname "$0")/../.." && pwd)
backends=${BACKENDS:-ekf graph}
for run in "$out"/*/; do
  run=${run%/}
  name=$(basename "$run")
  case "$name" in *.*) continue ;; esac  # a copy, a partial or scratch directory
  [ -f "$run/metrics.json" ] || continue
  if [ -n "$only" ] && ! echo "$name" | grep -Eq -- "$only"; then continue; fi
  for be in $backends; do
    dst="$run.$be"
    [ -f "$dst/metrics.json" ] && [ -f "$dst.done" ] && continue
    rm -rf "$dst" "$dst.slam" "$dst.done"
    mkdir -p "$dst"
    for d in sensors truth; do cp -al "$run/$d" "$dst/$d"; done
    for f in "$run"/*; do
      case "$(basename "$f")" in sensors | truth) ;; *) cp -r "$f" "$dst/" ;; esac
    done
    case "$be" in
      ekf) keys='  backend: "ekf"\n  estimate_roll_bias: false' ;;
      graph) keys='  backend: "graph"\n  estimate_roll_bias: false' ;;
      graph_rb) keys='  backend: "graph"\n  estimate_roll_bias: true' ;;
      *) echo "backend-runs.sh: unknown back end $be" >&2; exit 2 ;;
    esac
    # (scenario.resolved.yaml lists every key: replace the two lines of the slam section)
    sed -i -e '/^  backend: /d' -e "s/^  estimate_roll_bias: .*/$keys/" "$dst/scenario.resolved.yaml"
    /usr/bin/time -f "%U" -o "$dst.time" "$build/tools/seatwin" slam "$dst" --out "$dst.slam" > "$dst.log" 2>&1 ||
      { echo "$name $be: seatwin slam failed (see $dst.log)"; continue; }
    rm -rf "$dst/est" && cp -r "$dst.slam/est" "$dst/est" && rm -rf "$dst.slam"
    "$build/tools/seatwin" eval "$dst" >> "$dst.log" 2>&1 || { echo "$name $be: seatwin eval failed"; continue; }
    touch "$dst.done"
    echo "$name $be: $(cat "$dst.time") s"
  done
done
/usr/bin/python3 "$here/tools/report/backend_tables.py" "$out" > "$out/backends.md"
echo "tables: $out/backends.md"
