#!/usr/bin/env bash
# The sanitizer job (CI after `make test`, and `make sanitize`), issue 25 / docs/reliability.md:
#   tests/fuzz/sanitize.sh [BUILD_DIR=build-san] [JOBS=2]      (FUZZ_SECONDS=20 by default)
# 1. one clang build, ASan + UBSan + libFuzzer coverage (what `make fuzz` uses too), of the loaders only
#    (sim, scenes, mcap: ≈ 31 translation units): their unit tests, the fuzz replays of the seed corpora and
#    regressions, then each of the fuzzers gltf, dataset, mcap for FUZZ_SECONDS (a crash, a sanitizer report
#    or a leak fails), from libFuzzer seed FUZZ_SEED=1 (reproducible: a new find comes from `make fuzz`, whose
#    runs each draw a seed, not from the luck of a landing);
# 2. TSan: the worker pool of the run loop (sim/parallel_for.h, its tests) with tests/fuzz/tsan.supp.
# Not here (the 10-minute budget): the scenario loader's fuzzer, scenarios_test and the short scenarios under
# ASan, which need every module in the clang build (`SEATWIN_SAN_FULL=1` adds them), nor TSan on a whole short
# run at --threads 2, which needs every module in the TSan build (`SEATWIN_TSAN_FULL=1` adds it:
# tests/fuzz/tsan_full.sh, in BUILD_DIR-tsan).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build-san}
jobs=${2:-2}
seconds=${FUZZ_SECONDS:-20}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
common=(-DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -gline-tables-only -DNDEBUG"
  -DCMAKE_CXX_COMPILER=clang++-14 -DSEATWIN_WERROR=OFF "${launcher[@]}")
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

# ---- 1. ASan + UBSan
unit=(tests/sim/sim_test tests/scenes/scenes_gltf_io_test tests/scenes/scenes_world_config_test
  tests/scenes/scenes_triangle_grid_test tests/scenes/scenes_mesh_builders_test)
fuzz=(gltf dataset mcap)
if [[ -n "${SEATWIN_SAN_FULL:-}" ]]; then
  unit+=(tests/scenarios/scenarios_test tests/fuzz/fuzz_hostile_inputs_test)
  fuzz+=(scenario)
fi
targets=()
for u in "${unit[@]}"; do targets+=("$(basename "$u")"); done
for f in "${fuzz[@]}"; do targets+=("fuzz_$f" "fuzz_replay_$f"); done
[[ -n "${SEATWIN_SAN_FULL:-}" ]] && targets+=(seatwin)
cmake -S . -B "$build" "${common[@]}" -DSEATWIN_SANITIZE=address,undefined -DSEATWIN_FUZZ=ON >/dev/null
cmake --build "$build" -j"$jobs" --target "${targets[@]}"
for u in "${unit[@]}"; do
  echo "sanitize: $u"
  "$build/$u" --gtest_brief=1
done
for f in "${fuzz[@]}"; do
  "$build/tests/fuzz/fuzz_replay_$f" tests/fuzz/corpus/$f tests/fuzz/regressions/$f | tail -1
done
if [[ -n "${SEATWIN_SAN_FULL:-}" ]]; then
  "$build/tools/seatwin" run scenarios/reference/all_sensors_short.yaml --quiet --threads 2 --overwrite \
    --out "$build/san_runs/all_sensors_short"
fi
FUZZ_SEED=${FUZZ_SEED:-1} bash tests/fuzz/run.sh "$build" "$seconds" "${fuzz[@]}"

# ---- 2. TSan
cmake -S . -B "$build-tsan" "${common[@]}" -DSEATWIN_SANITIZE=thread >/dev/null
cmake --build "$build-tsan" -j"$jobs" --target tsan_worker_pool_test
TSAN_OPTIONS="halt_on_error=1:suppressions=$PWD/tests/fuzz/tsan.supp" \
  "$build-tsan/tests/fuzz/tsan_worker_pool_test" --gtest_brief=1
if [[ -n "${SEATWIN_TSAN_FULL:-}" ]]; then
  bash tests/fuzz/tsan_full.sh "$build-tsan" "$jobs"
fi
echo "sanitize: ASan + UBSan (${#unit[@]} unit tests, ${#fuzz[@]} fuzzers ${seconds} s each) and TSan passed"
