#!/usr/bin/env bash
# Static check that every CI tier installs what its own build needs on a bare
# machine (issue: the fuzz tier once relied on a by-hand libomp-dev). The real
# check is scripts/fresh-root-ci.sh (CI inside a fresh minimal Debian 12 root);
# this one runs in the main suite and catches the known ways to get it wrong:
#  - a tier calling apt-get itself (with a "command -v" guard that a partly
#    provisioned machine satisfies) instead of scripts/setup.sh, which checks
#    every package with dpkg;
#  - a tier that builds with clang (presets with CMAKE_CXX_COMPILER clang++)
#    without LLVM's OpenMP and compiler-rt, which find_package(OpenMP) and the
#    sanitizers need; an MPI build without Open MPI; the store tier without
#    PostgreSQL;
#  - a tier run by .ci/run but missing from the README's tier table.
# Usage: check_tier_packages.sh REPO_ROOT
set -uo pipefail
root=${1:?usage: check_tier_packages.sh REPO_ROOT}
cd "$root" || exit 2
fail=0
err() { echo "check_tier_packages: $*" >&2; fail=1; }

# Packages a tier passes to scripts/setup.sh (all setup.sh lines joined).
setup_args() { grep -E '(^|[ "/])scripts/setup\.sh' "$1" | sed 's/#.*//' | sed -E 's/.*scripts\/setup\.sh"?//' | tr '\n' ' '; }

clang_presets=$(/usr/bin/python3 - <<'PY' 2>/dev/null || sed -n 's/.*"name": "\(tsan\|fuzz\)".*/\1/p' CMakePresets.json
import json
p = json.load(open("CMakePresets.json"))
print(" ".join(c["name"] for c in p["configurePresets"]
               if "clang" in c.get("cacheVariables", {}).get("CMAKE_CXX_COMPILER", "")))
PY
)
[[ -n $clang_presets ]] || err "found no clang preset in CMakePresets.json (expected tsan, fuzz)"

for t in .ci/tiers/*.sh; do
  if grep -nE '^[^#]*apt-get[[:space:]]+install' "$t"; then
    err "$t calls apt-get install itself; name the packages to scripts/setup.sh instead"
  fi
  if ! grep -qE '^[^#]*scripts/setup\.sh' "$t"; then
    err "$t never calls scripts/setup.sh: on a bare machine its build has nothing installed"
  fi
  args=" $(setup_args "$t") "
  for preset in $clang_presets; do
    if grep -qE "^[^#]*--preset[= ]+$preset\b" "$t"; then
      for p in clang libomp-dev libclang-rt-14-dev; do
        [[ $args == *" $p "* ]] || err "$t builds preset '$preset' (clang) but does not install $p"
      done
    fi
  done
  if grep -qE '^[^#]*PEEPLOC_WITH_MPI=ON' "$t"; then
    for p in openmpi-bin libopenmpi-dev; do
      [[ $args == *" $p "* ]] || err "$t builds with MPI but does not install $p"
    done
  fi
  if grep -qE '^[^#]*initdb' "$t"; then
    [[ $args == *" postgresql "* ]] || err "$t starts PostgreSQL but does not install postgresql"
  fi
done

# Every tier .ci/run runs is a row of the README's tier table.
while read -r name script; do
  grep -qE "^\| $name \| \`$script" README.md ||
    err "tier '$name' ($script) runs in .ci/run but is not in README.md's tier table"
done < <(sed -n 's/^tier \([a-z-]*\) \([^ ]*\).*/\1 \2/p' .ci/run)

if [[ $fail == 0 ]]; then echo "check_tier_packages: every tier installs its own packages"; fi
exit "$fail"
