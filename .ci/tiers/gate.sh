#!/usr/bin/env bash
# CI tier: the accuracy regression gate (docs/accuracy-gate.md). Builds
# `peeploc` in Release in its own build dir and runs `peeploc check` against
# bench/accuracy/baseline.csv (paper floorplans at the baseline's seeds).
# Fails when any statistic moved beyond its tolerance.
set -euo pipefail
cd "$(dirname "$0")/../.."
scripts/setup.sh   # self-contained: the main build's packages on a bare machine
start=$(date +%s)
source .ci/lib/main_build.sh   # $build, $jobs: the main Release build, reused
ninja -C "$build" -j"$jobs" peeploc
status=0
"$build/app/peeploc" check --baseline bench/accuracy/baseline.csv || status=$?
echo "gate tier finished in $(( $(date +%s) - start )) s (status $status)"
exit "$status"
