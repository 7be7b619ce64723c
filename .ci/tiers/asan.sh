#!/usr/bin/env bash
# CI tier: the whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (CMake preset `asan`: clang 14, -O1 -gline-tables-only, -fsanitize=address,undefined,
# -fno-sanitize-recover=undefined, so any UB finding fails its test). Leaks are
# reported (detect_leaks=1) and any finding aborts the test (abort_on_error=1).
# The same build (build-asan) carries libFuzzer's coverage instrumentation
# (-fsanitize=fuzzer-no-link) and the fuzz targets, so the fuzz-smoke tier that
# follows compiles nothing: one sanitized build of the project per CI run, not two
# (the GCC -O2 -g ASan build alone took ~20 of CI's 45 minutes). -O1 with line
# tables only is what OSS-Fuzz builds sanitizers with: findings keep file:line.
# Reduced set: PEEPLOC_ASAN_EXCLUDE (a ctest -E regex) leaves out the slowest
# end-to-end cases, which run unsanitized in tier 1; set it to "" for all.
set -euo pipefail
cd "$(dirname "$0")/../.."
# Self-contained: the main build's packages on a bare machine, plus clang, LLVM's
# OpenMP and compiler-rt (the sanitizer and libFuzzer runtimes).
scripts/setup.sh clang libomp-dev libclang-rt-14-dev
start=$(date +%s)
jobs=${PEEPLOC_JOBS:-2}
cmake --preset asan >/dev/null
ninja -C build-asan -j"$jobs"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# libhdf5 leaks a little on corrupt files (tests/hardening/lsan.supp).
export LSAN_OPTIONS=suppressions=$PWD/tests/hardening/lsan.supp
# The paper-figure regression gate and the full paper run take minutes even
# unsanitized; under ASan they would dominate CI's 45 minutes.
exclude=${PEEPLOC_ASAN_EXCLUDE-"^(Gate|GateCli|PaperRun)\\."}
status=0
if [[ -n "$exclude" ]]; then
  ctest --test-dir build-asan -j"$jobs" --output-on-failure --timeout 900 -E "$exclude" || status=$?
else
  ctest --test-dir build-asan -j"$jobs" --output-on-failure --timeout 900 || status=$?
fi
echo "asan tier finished in $(( $(date +%s) - start )) s (status $status)"
exit "$status"
