#!/usr/bin/env bash
# Installs what PeepLoc needs from Debian's packages, only what is missing.
# Idempotent and quiet when everything is there (a dpkg query, no apt-get).
#
# Usage: scripts/setup.sh [EXTRA_PACKAGE...]
#   With no argument: the packages of the main Release build and its tests.
#   With arguments: those packages as well; each CI tier names what its own
#   build needs beyond the main one (e.g. .ci/tiers/fuzz-smoke.sh: clang,
#   libomp-dev, libclang-rt-14-dev), so that every tier works on a bare minimal
#   Debian 12 (scripts/fresh-root-ci.sh checks exactly that).
# Presence is decided per package by dpkg, never by "is some command on PATH":
# a machine with clang but without LLVM's OpenMP once passed that way and a
# fresh machine did not.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config git
  libeigen3-dev libceres-dev libyaml-cpp-dev libhdf5-dev
  libgtest-dev libgmock-dev libbenchmark-dev libgeographiclib-dev
  libxgboost-dev libsqlite3-dev libpq-dev sqlite3
  python3 python3-numpy python3-scipy python3-h5py python3-matplotlib python3-pandas python3-yaml
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "setup: installing ${missing[*]}" >&2
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
# A fresh machine has no package lists yet; update once per setup run that
# installs anything (cheap next to the install itself).
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done" >&2
