#!/usr/bin/env bash
# CI tier: packaging (docs/packaging.md). Builds PeepLoc in Release, installs it
# with `cmake --install` into a temporary prefix, then configures, builds and
# runs tests/package_consumer (an estimator written outside the tree that links
# peeploc::estimators through find_package(peeploc)) against that prefix only.
set -euo pipefail
cd "$(dirname "$0")/../.."
scripts/setup.sh   # self-contained: the main build's packages on a bare machine
start=$(date +%s)
source .ci/lib/main_build.sh   # $build, $jobs: the main Release build, reused
prefix=$(mktemp -d /tmp/peeploc-prefix.XXXXXX)
consumer_build=$(mktemp -d /tmp/peeploc-consumer.XXXXXX)
trap 'rm -rf "$prefix" "$consumer_build"' EXIT

ninja -C "$build" -j"$jobs"
cmake --install "$build" --prefix "$prefix" >/dev/null

# What a user gets: the executable, the package files, headers and libraries.
test -x "$prefix/bin/peeploc"
test -f "$prefix/lib/cmake/peeploc/peeplocConfig.cmake"
test -f "$prefix/lib/cmake/peeploc/peeplocTargets.cmake"
test -f "$prefix/include/peeploc/estimators/estimator.h"
test -f "$prefix/lib/libpeeploc_estimators.a"
"$prefix/bin/peeploc" --help >/dev/null

# The consumer sees only the prefix (and the system's dependencies).
cmake -S tests/package_consumer -B "$consumer_build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
ninja -C "$consumer_build"
"$consumer_build/consumer"
"$consumer_build/consumer_app" >/dev/null
echo "package tier finished in $(( $(date +%s) - start )) s"
