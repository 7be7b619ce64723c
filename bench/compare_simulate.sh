#!/usr/bin/env bash
# Alternates BM_SimulateScenarioA/keep_rows:1 (medians of 5 repetitions) over
# several Release build directories for ROUNDS rounds, so that every build sees
# the same spells of this shared VM (docs/benchmarks.md, "Round 3 together":
# single figures jump by up to 1.4x between spells, ratios between builds hold).
# Prints one line per round and build: round, build, CPU-time median (ms),
# 1-minute load average; then each build's sorted medians and their median.
# Usage: bench/compare_simulate.sh [ROUNDS] BUILD_DIR...
set -euo pipefail
rounds=8
if [[ $# -gt 0 && $1 =~ ^[0-9]+$ ]]; then rounds=$1; shift; fi
[[ $# -ge 1 ]] || { echo "usage: $0 [ROUNDS] BUILD_DIR..." >&2; exit 2; }
for b in "$@"; do
  [[ -x $b/bench/simulate_benchmark ]] || { echo "$0: $b/bench/simulate_benchmark: not built" >&2; exit 2; }
done
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
for ((i = 1; i <= rounds; ++i)); do
  for b in "$@"; do
    ms=$("$b/bench/simulate_benchmark" --benchmark_filter='BM_SimulateScenarioA/keep_rows:1$' \
      --benchmark_repetitions=5 --benchmark_report_aggregates_only=true 2>/dev/null |
      awk '/_median/ {print $4}') || true
    # A benchmark that failed (no scenario found, an error) prints no median: say so and stop, rather than
    # printing the load average in the time column.
    [[ -n $ms ]] || { echo "$0: $b/bench/simulate_benchmark gave no median (run it by hand to see why)" >&2; exit 1; }
    echo "$i $b $ms $(cut -d' ' -f1 /proc/loadavg)" | tee -a "$out"
  done
done
for b in "$@"; do
  awk -v b="$b" '$2 == b {print $3}' "$out" | sort -g |
    awk -v b="$b" '{v[NR] = $1; s = s " " $1}
      END {m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; print b ":" s "  median " m " ms"}'
done
