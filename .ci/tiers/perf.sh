#!/usr/bin/env bash
# CI tier: performance regressions, robust to noisy machines (issue 20,
# docs/benchmarks.md "Instruction-count gate"). callgrind counts the
# instructions of fixed workloads (bench/perf/perf_workloads: Simulate(A), AP
# discovery on 10k samples, 200 client fixes, 500 EKF tracker steps) in the
# project's own code only (the workload executable's object: not glibc, libm,
# libstdc++, libgomp, hdf5, whose per-CPU code choices would move the counts);
# more than 2 % over bench/perf/baseline.csv fails. A self-check first shows
# that a deliberately slowed run (--slowdown 0.05: 5 % more client fixes inside
# the measured region) fails the comparison. Then Google Benchmark's wall times
# of the same operations are printed, never gated (they follow the machine's load).
#
#   .ci/tiers/perf.sh                    the gate
#   .ci/tiers/perf.sh --update-baseline  rewrite bench/perf/baseline.csv from this
#                                        tree (a deliberate change: say why in the commit)
set -euo pipefail
cd "$(dirname "$0")/../.."
start=$(date +%s)
update=0
case "${1:-}" in
  "") ;;
  --update-baseline) update=1 ;;
  *) echo "usage: .ci/tiers/perf.sh [--update-baseline]" >&2; exit 2 ;;
esac
scripts/setup.sh valgrind
source .ci/lib/main_build.sh   # $build, $jobs: the main Release build, reused
ninja -C "$build" -j"$jobs" perf_workloads simulate_benchmark estimators_benchmark tracking_benchmark
py=/usr/bin/python3
compare=bench/perf/perf_compare.py
baseline=bench/perf/baseline.csv
out=$build/perf
rm -rf "$out" && mkdir -p "$out"

# callgrind collects inside peeploc_perf_measured() only (setup not counted).
measure() {  # measure NAME OUTFILE [workload args...]
  local name=$1 file=$2; shift 2
  if ! OMP_NUM_THREADS=1 valgrind --tool=callgrind --collect-atstart=no \
      --toggle-collect=peeploc_perf_measured --callgrind-out-file="$file" \
      "$build/bench/perf/perf_workloads" "$name" "$@" >"$file.log" 2>&1; then
    echo "perf: $name failed under callgrind:" >&2
    tail -20 "$file.log" >&2
    exit 1
  fi
}

workloads=(simulate_a ap_discovery_10k client_fix tracker_step)
specs=()
for w in "${workloads[@]}"; do
  measure "$w" "$out/$w.callgrind"
  specs+=("$w=$out/$w.callgrind")
done
"$py" "$compare" count perf_workloads "${specs[@]}" >"$out/measured.csv"

if [[ $update == 1 ]]; then
  "$py" "$compare" update "$baseline" "$out/measured.csv"
  cat "$baseline"
  exit 0
fi

# Self-check: the gate must fail on a real slowed run, with the message naming it.
measure client_fix "$out/slowed.callgrind" --slowdown 0.05
"$py" "$compare" count perf_workloads "client_fix=$out/slowed.callgrind" >"$out/slowed.csv"
{ grep '^workload,' "$baseline"; grep '^client_fix,' "$baseline"; } >"$out/baseline_client_fix.csv"
if "$py" "$compare" compare "$out/baseline_client_fix.csv" "$out/slowed.csv" >"$out/slowed.log" 2>&1; then
  echo "perf: self-check failed: a 5 % slowed client_fix passed the gate:" >&2
  cat "$out/slowed.log" >&2
  exit 1
fi
grep -q '^perf gate: client_fix: own-code instructions' "$out/slowed.log" || {
  echo "perf: self-check: unexpected message:" >&2; cat "$out/slowed.log" >&2; exit 1; }
echo "perf: self-check ok (a 5 % slowed client_fix fails the gate)"

echo "== own-code instructions (callgrind Ir) against $baseline, tolerance 2 %"
status=0
"$py" "$compare" compare "$baseline" "$out/measured.csv" || status=$?

echo "== wall times (Google Benchmark, printed, not gated; load: $(cut -d' ' -f1-3 /proc/loadavg))"
bench() {  # bench BINARY FILTER (from the build directory: source_dir.h's path may be relative)
  local lines
  lines=$(cd "$build" && "bench/$1" --benchmark_filter="$2" --benchmark_min_time=0.2 2>/dev/null | grep -E '^BM_') || true
  echo "$lines"
  if [[ -z $lines || $lines == *"ERROR OCCURRED"* ]]; then echo "perf: $1 failed" >&2; status=1; fi
}
bench simulate_benchmark 'BM_SimulateScenarioA/keep_rows:1$'
bench estimators_benchmark 'BM_ApDiscovery/10000/3$|BM_ClientFix/9$'
bench tracking_benchmark 'BM_EkfUpdate/10$'
echo "perf tier: $(( $(date +%s) - start )) s"
exit "$status"
