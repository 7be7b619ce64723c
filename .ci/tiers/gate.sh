#!/usr/bin/env bash
# CI tier: the accuracy regression gate (docs/accuracy-gate.md). Builds
# `peeploc` in Release in its own build dir and runs `peeploc check` against
# bench/accuracy/baseline.csv (paper floorplans at the baseline's seeds).
# Fails when any statistic moved beyond its tolerance.
set -euo pipefail
cd "$(dirname "$0")/../.."
scripts/setup.sh   # self-contained: the main build's packages on a bare machine
start=$(date +%s)
# Reuses the main Release build (PEEPLOC_BUILD_DIR, default build/, as
# scripts/build.sh makes it) so CI compiles the tree once for these tiers.
build=${PEEPLOC_BUILD_DIR:-build}
jobs=${PEEPLOC_JOBS:-2}
[[ -f "$build/build.ninja" ]] || cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
ninja -C "$build" -j"$jobs" peeploc
status=0
"$build/app/peeploc" check --baseline bench/accuracy/baseline.csv || status=$?
echo "gate tier finished in $(( $(date +%s) - start )) s (status $status)"
exit "$status"
