#!/usr/bin/env bash
# CI tier: ThreadSanitizer over the OpenMP paths: the estimators' parallel AP
# and client fits, simulate (walks and test points), the streamed simulate and
# the sweep runner, each through its 1-vs-2-thread determinism test with
# OMP_NUM_THREADS=2. Built with clang and LLVM's libomp (preset `tsan`):
# GCC's libgomp is not instrumented and reports false races on its own
# barriers. libomp is not instrumented either; LLVM's Archer tool
# (libarcher.so, loaded through OMPT with OMP_TOOL_LIBRARIES) tells TSan about
# its barriers, locks and task dependences, so only races in our code remain.
# Only the test binaries that run threads are built (the tier's cost is the
# sanitized build). PEEPLOC_TSAN_CLI=1 adds the sweep CLI test (threads and
# shards through the peeploc binary), which also builds the whole app.
# PEEPLOC_TSAN_BUILD_DIR and PEEPLOC_CMAKE_ARGS (e.g. a ccache launcher) are for
# local runs.
set -euo pipefail
cd "$(dirname "$0")/../.."
start=$(date +%s)
jobs=${PEEPLOC_JOBS:-2}
build=${PEEPLOC_TSAN_BUILD_DIR:-build-tsan}
# clang, LLVM's libomp with Archer (libomp-dev) and the TSan runtime.
scripts/setup.sh clang libomp-dev libclang-rt-14-dev
archer=$(ls /usr/lib/llvm-*/lib/libarcher.so 2>/dev/null | sort -V | tail -n 1 || true)
# shellcheck disable=SC2086
cmake --preset tsan -B "$build" ${PEEPLOC_CMAKE_ARGS:-} >/dev/null
targets=(estimators_ranging_estimators_test sim_simulate_test sim_simulate_stream_test
         sweep_runner_test)
tests='RangingEstimators\.IdenticalForAnyThreadCount|SimulateSmall\.SameSeedIsIdentical|SimulateStream\.SampleDoesNotDependOnThreads|SweepRunnerTest\.OneAndTwoThreads'
if [[ ${PEEPLOC_TSAN_CLI:-0} == 1 ]]; then
  targets+=(sweep_cli_test peeploc)
  tests+='|SweepCliTest\.ThreadsAndShards'
fi
ninja -C "$build" -j"$jobs" "${targets[@]}"
built=$(date +%s)
export OMP_NUM_THREADS=2
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1"
if [[ -n "$archer" ]]; then
  export OMP_TOOL_LIBRARIES=$archer
else
  echo "warning: libarcher.so not found; libomp's own synchronisation may show as races"
fi
status=0
ctest --test-dir "$build" --output-on-failure --timeout 900 -R "$tests" || status=$?
echo "tsan tier finished in $(( $(date +%s) - start )) s (build $(( built - start )) s, tests $(( $(date +%s) - built )) s; status $status)"
exit "$status"
