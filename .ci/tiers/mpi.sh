#!/usr/bin/env bash
# CI tier: the MPI sweep (issue 5, docs/sweeps.md). Builds peeploc with
# -DPEEPLOC_WITH_MPI=ON (Debian openmpi-bin libopenmpi-dev, installed here when
# missing and run as root), runs one small sweep single-process (an MPI
# singleton, no mpirun) and over 2 ranks with mpirun, and compares the sweep.h5
# and CSV files byte for byte; then runs the MPI ctest cases (SweepMpiTest.*:
# 1/2 ranks, a shard over 2 ranks merged, 2 ranks resuming a SIGKILLed sweep).
# Exits non-zero on any difference or failure.
set -euo pipefail
cd "$(dirname "$0")/../.."
start=$(date +%s)
build=build-mpi
jobs=${PEEPLOC_JOBS:-2}
scripts/setup.sh openmpi-bin libopenmpi-dev
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPEEPLOC_WITH_MPI=ON >/dev/null
ninja -C "$build" -j"$jobs" peeploc sweep_mpi_test
peeploc="$PWD/$build/app/peeploc"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# 4 points x 3 replicates of the small example scenario.
cat > "$work/spec.yaml" <<YAML
name: mpi_tier
base: $PWD/scenarios/examples/minimal.yaml
replicates: 3
estimators: [peeploc, naive]
grid:
  crowd.walks: [2, 3]
  test_points.count: [5, 8]
YAML
# The same command line in two directories: the provenance attribute
# (command_line) is then the same, so cmp compares every byte.
mkdir -p "$work/single" "$work/ranks2"
t0=$(date +%s.%N)
(cd "$work/single" && "$peeploc" sweep "$work/spec.yaml" -o sweep.h5 --csv sweep.csv --quiet)
t1=$(date +%s.%N)
# --oversubscribe: 2 ranks on a machine mpirun may count as fewer slots;
# --allow-run-as-root: CI runs as root.
(cd "$work/ranks2" && mpirun --oversubscribe --allow-run-as-root -np 2 \
  "$peeploc" sweep "$work/spec.yaml" -o sweep.h5 --csv sweep.csv --quiet)
t2=$(date +%s.%N)
cmp "$work/single/sweep.h5" "$work/ranks2/sweep.h5"
cmp "$work/single/sweep.csv" "$work/ranks2/sweep.csv"
awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN { printf "mpi tier: 12 runs, 1 process %.2f s, 2 ranks %.2f s: identical bytes\n", b - a, c - b }' 

ctest --test-dir "$build" -R '^SweepMpiTest\.' --output-on-failure --timeout 600
echo "mpi tier finished in $(( $(date +%s) - start )) s"
