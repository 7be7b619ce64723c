# Sourced by the tiers that reuse the main Release build (bench-smoke, gate,
# package), so CI compiles the tree once for them: $build is that build's
# directory (PEEPLOC_BUILD_DIR, default build/, as scripts/build.sh makes it),
# configured here if it is not yet; $jobs is ninja's -j (PEEPLOC_JOBS, 2).
build=${PEEPLOC_BUILD_DIR:-build}
jobs=${PEEPLOC_JOBS:-2}
[[ -f "$build/build.ninja" ]] || cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
