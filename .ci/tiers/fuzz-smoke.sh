#!/usr/bin/env bash
# CI tier: builds the libFuzzer targets (preset `asan`, build-asan: clang,
# ASan+UBSan, -fsanitize=fuzzer; after the asan tier they are built already) and
# runs each over its seed corpus (fuzz/corpus/<target>) and its regression
# inputs (fuzz/regressions/<target>), then fuzzes each for
# PEEPLOC_FUZZ_SECONDS (default 20) s. Any crash, leak, UB, timeout (> 10 s per
# input) or out-of-memory (> 2 GB) fails the tier; libFuzzer writes the input
# as crash-*/timeout-*/oom-* into $artifacts for the regression set.
set -euo pipefail
cd "$(dirname "$0")/../.."
start=$(date +%s)
jobs=${PEEPLOC_JOBS:-2}
seconds=${PEEPLOC_FUZZ_SECONDS:-20}
# clang, LLVM's OpenMP (find_package(OpenMP) with clang needs libomp) and
# compiler-rt (libFuzzer and the sanitizer runtimes), beside the main build's.
scripts/setup.sh clang libomp-dev libclang-rt-14-dev
cmake --preset asan >/dev/null
targets=(scenario sweep record phone_inputs h5_schema interchange)
ninja -C build-asan -j"$jobs" "${targets[@]/%/_fuzzer}"
artifacts=build-asan/artifacts
mkdir -p "$artifacts"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# libhdf5 leaks a little on corrupt files (tests/hardening/lsan.supp).
export LSAN_OPTIONS=suppressions=$PWD/tests/hardening/lsan.supp
status=0
for t in "${targets[@]}"; do
  bin=build-asan/fuzz/${t}_fuzzer
  work=build-asan/corpus-work/$t
  mkdir -p "$work"
  inputs=(fuzz/corpus/"$t")
  [[ -d fuzz/regressions/$t ]] && inputs+=(fuzz/regressions/"$t")
  echo "== $t: replay ${inputs[*]}"
  "$bin" -runs=0 "${inputs[@]}" 2>&1 | tail -n 2 || status=1
  echo "== $t: fuzz ${seconds} s"
  # New inputs go to $work (the checked-in corpus stays as it is).
  if ! "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
      -print_final_stats=1 -artifact_prefix="$artifacts/$t-" "$work" "${inputs[@]}" \
      >"build-asan/$t.log" 2>&1; then
    status=1
    tail -n 40 "build-asan/$t.log"
  fi
  grep -E '^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+ *DONE' "build-asan/$t.log" | tr '\n' ' '
  echo
done
echo "fuzz-smoke tier finished in $(( $(date +%s) - start )) s (status $status)"
exit "$status"
