#!/usr/bin/env bash
# Sweep throughput (runs per second) for 1 and 2 threads and, when BUILD_DIR was
# configured with -DPEEPLOC_WITH_MPI=ON, for 1 and 2 MPI ranks of one thread,
# and the scaling efficiency  E = (rate_2 / rate_1) / 2  (issue 5 targets
# E >= 0.9 on 2 cores). Every output is compared byte for byte with the
# 1-thread file. The 1-minute load average is printed with every figure: wall
# figures mean little when other work shares the cores, so the CPU seconds per
# run are printed too (CPU efficiency = cpu_1 / cpu_2: extra CPU the parallel
# run spends, e.g. spinning, serial sections, MPI start-up).
# Usage: bench/sweep_throughput.sh [BUILD_DIR] [REPLICATES]
# The sweep is floorplan A with REPLICATES (default 16) runs of equal cost, so
# the split over threads / ranks is not limited by one long run.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
reps="${2:-16}"
peeploc="$build/app/peeploc"
mpi=0
grep -q '^PEEPLOC_WITH_MPI:BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null && mpi=1
mpirun_flags=(--oversubscribe --allow-run-as-root)
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cat > "$work/bench.yaml" <<YAML
name: throughput
base: $here/scenarios/paper/A.yaml
replicates: $reps
estimators: [peeploc, naive]
YAML
load() { cut -d' ' -f1 /proc/loadavg; }
# measure LABEL THREADS [LAUNCHER...]: one sweep into $work/LABEL.h5; prints
# "RATE CPU": runs per wall second, and CPU seconds (user + sys of the process
# tree, mpirun's ranks included) per run. Each sweep runs in its own directory
# with the same relative output name, so the recorded command line (the
# provenance attribute, which leaves -j out) is the same and cmp holds.
measure() {
  local label=$1 threads=$2
  shift 2
  mkdir -p "$work/$label.d"
  (cd "$work/$label.d" && /usr/bin/time -f "%e %U %S" -o "$work/$label.time" \
    "$@" "$peeploc" sweep "$work/bench.yaml" -o sweep.h5 -j "$threads" --quiet)
  mv "$work/$label.d/sweep.h5" "$work/$label.h5"
  read -r wall user sys < "$work/$label.time"
  python3 -c "print(f'{$reps / $wall:.3f} {($user + $sys) / $reps:.3f}')"
}
# line LABEL LOAD RATE CPU
line() { echo "$1: $3 runs/s, $4 CPU s/run   (load average before: $2)"; }
# report LABEL RATE1 CPU1 RATE2 CPU2: wall efficiency (rate_2 / rate_1) / 2;
# CPU efficiency cpu_1 / cpu_2 (1.0: parallel work costs no extra CPU; on a
# loaded machine this is the figure that says whether our code scales).
report() {
  python3 -c "print(f'$1: wall scaling efficiency {($4 / $2) / 2 * 100:.1f} %, CPU efficiency {$3 / $5 * 100:.1f} %')"
}
echo "runs: $reps (floorplan A, estimators peeploc naive), $(nproc) cores"
l=$(load); read -r t1 c1 < <(measure t1 1); line "threads 1" "$l" "$t1" "$c1"
l=$(load); read -r t2 c2 < <(measure t2 2); line "threads 2" "$l" "$t2" "$c2"
cmp "$work/t1.h5" "$work/t2.h5" && echo "1 and 2 threads: identical bytes"
report "threads 1 -> 2" "$t1" "$c1" "$t2" "$c2"
if [[ $mpi -eq 1 ]]; then
  l=$(load); read -r r1 d1 < <(measure r1 1 mpirun "${mpirun_flags[@]}" -np 1); line "ranks 1 (x 1 thread)" "$l" "$r1" "$d1"
  l=$(load); read -r r2 d2 < <(measure r2 1 mpirun "${mpirun_flags[@]}" -np 2); line "ranks 2 (x 1 thread)" "$l" "$r2" "$d2"
  cmp "$work/t1.h5" "$work/r1.h5" && cmp "$work/t1.h5" "$work/r2.h5" &&
    echo "1 and 2 ranks: identical bytes to 1 thread"
  report "ranks 1 -> 2" "$r1" "$d1" "$r2" "$d2"
else
  echo "ranks: not measured ($build was not configured with -DPEEPLOC_WITH_MPI=ON)"
fi
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
