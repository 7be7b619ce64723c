#!/usr/bin/env bash
# CI tier: build every Google Benchmark binary in Release and run each one for a
# token minimum time, so the benchmarks compile and run (never rot). The
# figures of such short runs mean nothing; docs/benchmarks.md has the real ones.
set -euo pipefail
cd "$(dirname "$0")/../.."
start=$(date +%s)
scripts/setup.sh
source .ci/lib/main_build.sh   # $build, $jobs: the main Release build, reused
# Every <unit>_benchmark target bench/CMakeLists.txt defines.
mapfile -t targets < <(ninja -C "$build" -t targets all | sed -n 's/^\([a-z_0-9]*_benchmark\): .*/\1/p' | grep -v '^cmake_' | sort -u)
if [[ ${#targets[@]} -eq 0 ]]; then
  echo "bench-smoke: no benchmark targets found" >&2
  exit 1
fi
ninja -C "$build" -j"$jobs" "${targets[@]}"
failed=0
for t in "${targets[@]}"; do
  bin="$build/bench/$t"
  echo "== $t"
  # The joint solve's 100-walk crowd takes minutes per iteration (docs/benchmarks.md):
  # the smoke run keeps floorplan A's 10 walks, which exercise the same code.
  filter=()
  [[ $t == joint_benchmark ]] && filter=(--benchmark_filter='BM_JointSolve/10/')
  if ! "$bin" --benchmark_min_time=0.01 "${filter[@]}" >/dev/null 2>"$build/$t.stderr"; then
    echo "bench-smoke: $t failed:" >&2
    tail -20 "$build/$t.stderr" >&2
    failed=1
  fi
done
echo "bench-smoke tier: ${#targets[@]} benchmarks in $(( $(date +%s) - start )) s"
exit "$failed"
