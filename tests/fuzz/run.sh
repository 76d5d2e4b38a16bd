#!/usr/bin/env bash
# Runs every libFuzzer target of a SEATWIN_FUZZ build for N seconds each (make fuzz FUZZ_SECONDS=N, and CI):
#   tests/fuzz/run.sh BUILD_DIR SECONDS [TARGET...]
# Each starts from its seed corpus (tests/fuzz/corpus/<t>, read only: new inputs go to BUILD_DIR/fuzz/<t>/corpus)
# and the regression inputs; a crash, a sanitizer report, a leak or a timeout (> 10 s on one input) fails the
# run, leaving the input in BUILD_DIR/fuzz/<t>/ (crash-*, leak-*, timeout-*): fix it, then add the input to
# tests/fuzz/regressions/<t>/. Prints one line per target: executions, coverage (cov, ft), corpus size.
# FUZZ_SEED=N fixes libFuzzer's seed (CI's sanitizer job: 1, so a run is reproducible and a landing does not
# depend on the luck of the draw); unset or 0, each run draws its own (make fuzz: exploration).
set -uo pipefail
build=${1:?build dir}
seconds=${2:?seconds}
shift 2
targets=("$@")
[[ ${#targets[@]} -eq 0 ]] && targets=(scenario gltf dataset mcap)
src=$(cd "$(dirname "$0")" && pwd)
# leaks count; aborts on the first UBSan report (the build sets -fno-sanitize-recover); ASan's quarantine of freed
# memory at 32 MB, not 256: MCAP's decompression buffers then reuse mapped pages instead of faulting in fresh ones
# (fuzz_mcap: 2.4 -> 1.0 s of CPU for 300 runs of the zstd seed), at the cost of catching a use after free only
# within the last 32 MB freed
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=0:quarantine_size_mb=32}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=()
for t in "${targets[@]}"; do
  exe="$build/tests/fuzz/fuzz_$t"
  work="$build/fuzz/$t"
  mkdir -p "$work/corpus"
  log="$work/log.txt"
  # -rss_limit_mb: a hostile input may not make the process swap; -max_len: seeds up to 128 kB
  "$exe" -seed="${FUZZ_SEED:-0}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=131072 -print_final_stats=1 \
    -artifact_prefix="$work/" "$work/corpus" "$src/corpus/$t" "$src/regressions/$t" >"$log" 2>&1
  rc=$?
  execs=$(grep -oP 'stat::number_of_executed_units:\s*\K[0-9]+' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  echo "fuzz_$t: rc=$rc executions=${execs:-?} ${last}"
  if [[ $rc -ne 0 ]]; then
    failed+=("$t")
    grep -E "ERROR|SUMMARY|runtime error|Test unit written" "$log" | head -20
  fi
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz: FAILED: ${failed[*]} (logs and inputs in $build/fuzz/)"
  exit 1
fi
echo "fuzz: ${#targets[@]} targets, ${seconds} s each, no crash"
