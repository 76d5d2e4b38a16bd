#!/usr/bin/env bash
# TSan on a whole short run of the threaded run loop (issue 25, docs/reliability.md; a local path, not CI:
# the clang TSan build of every module takes about an hour on the shared 2-core VM):
#   tests/fuzz/tsan_full.sh [BUILD_DIR=build-san-tsan] [JOBS=1] [SCENARIO=scenarios/reference/all_sensors_short.yaml]
# also `make tsan-full` and `SEATWIN_TSAN_FULL=1 bash tests/fuzz/sanitize.sh` (after its worker-pool test).
# Builds only `seatwin` with -DSEATWIN_SANITIZE=thread (every module it links is instrumented), then runs the
# scenario at --threads 2: the multibeam's ping pipeline (sensors/mbes/ping_pipeline.h), the estimators' DR
# and SLAM threads (scenarios/online_estimator.h) and the worker pools of the evaluation all run. Any TSan
# report fails (exit code 66, TSan's), after the run has printed every report (halt_on_error=0), so one run
# lists them all. --no-report: the report is drawn by a Python child (no thread of ours), and a fork of a
# threaded TSan process is best avoided. Suppressions: tests/fuzz/tsan.supp (Debian's Embree and TBB only; our code never).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build-san-tsan}
jobs=${2:-1}
scenario=${3:-scenarios/reference/all_sensors_short.yaml}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -gline-tables-only -DNDEBUG" \
  -DCMAKE_CXX_COMPILER=clang++-14 -DSEATWIN_WERROR=OFF "${launcher[@]}" -DSEATWIN_SANITIZE=thread >/dev/null
cmake --build "$build" -j"$jobs" --target seatwin
out="$build/tsan_runs/$(basename "$scenario" .yaml)"
log="$build/tsan_runs/$(basename "$scenario" .yaml).tsan.txt"
mkdir -p "$(dirname "$out")"
start=$(date +%s)
rc=0
TSAN_OPTIONS="halt_on_error=0:exitcode=66:second_deadlock_stack=1:print_suppressions=1:suppressions=$PWD/tests/fuzz/tsan.supp" \
  "$build/tools/seatwin" run "$scenario" --quiet --threads 2 --no-report --overwrite --out "$out" 2>"$log" || rc=$?
reports=$(grep -c '^WARNING: ThreadSanitizer' "$log" || true)
echo "tsan_full: $(basename "$scenario") --threads 2: rc=$rc, $reports TSan reports, $(($(date +%s) - start)) s (log: $log)"
grep -E "^(WARNING|SUMMARY): ThreadSanitizer|^ThreadSanitizer: Matched|^ *[0-9]+ (race|called_from_lib):" "$log" | sort | uniq -c | head -20 || true
exit "$rc"
