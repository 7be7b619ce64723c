#!/usr/bin/env bash
# Runs CI exactly as a fresh CI machine would: `CI=true bash .ci/run`, as root,
# with no standard input, inside a freshly debootstrapped minimal Debian 12
# (bookworm, variant minbase) holding a fresh clone of this repository's
# committed HEAD (no build directory, no ccache, nothing installed by hand).
# Run it before a change to the build, the tiers or the dependencies: a tier
# that relies on a package only a by-hand step installed fails here.
#
# Usage (as root, on a Debian machine with network access to its mirror):
#   scripts/fresh-root-ci.sh [--keep] [--refresh] [--ref REF] [WORKDIR]
#     WORKDIR    where the root is unpacked (default /var/tmp/peeploc-fresh-root)
#     --ref REF  commit to clone (default HEAD of this checkout)
#     --keep     leave the root in place afterwards (to inspect a failure)
#     --refresh  debootstrap anew instead of reusing the cached pristine root
#   Extra tier settings pass through the environment: PEEPLOC_FUZZ_SECONDS,
#   PEEPLOC_JOBS, PEEPLOC_ASAN_EXCLUDE.
# The pristine root is debootstrapped once (about a minute) and kept as a
# tarball in /var/cache/peeploc/; each run unpacks a new copy. The log is
# WORKDIR.log; the exit status is .ci/run's.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
keep=0 refresh=0 ref=HEAD workdir=/var/tmp/peeploc-fresh-root
while (($#)); do
  case $1 in
    --keep) keep=1 ;;
    --refresh) refresh=1 ;;
    --ref) ref=${2:?--ref needs a commit}; shift ;;
    -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fresh-root-ci: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) workdir=$1 ;;
  esac
  shift
done
if [[ $(id -u) -ne 0 ]]; then
  echo "fresh-root-ci: must run as root (debootstrap, chroot and mounts)" >&2
  exit 2
fi
suite=bookworm
mirror=${PEEPLOC_DEBIAN_MIRROR:-http://deb.debian.org/debian}
cache=/var/cache/peeploc/$suite-minbase.tar
if ! command -v debootstrap >/dev/null; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null
fi
commit=$(git -C "$repo" rev-parse --verify "$ref^{commit}")

if [[ $refresh == 1 || ! -f $cache ]]; then
  echo "fresh-root-ci: debootstrap --variant=minbase $suite (once; cached in $cache)"
  tmp=$(mktemp -d /var/tmp/peeploc-debootstrap.XXXXXX)
  debootstrap --variant=minbase "$suite" "$tmp" "$mirror" >"$tmp.log" 2>&1 ||
    { tail -n 20 "$tmp.log" >&2; rm -rf "$tmp"; exit 1; }
  mkdir -p "$(dirname "$cache")"
  tar -C "$tmp" -cf "$cache.part" . && mv "$cache.part" "$cache"
  rm -rf "$tmp" "$tmp.log"
fi

umount_all() {
  for m in dev/shm dev/pts dev sys proc; do
    mountpoint -q "$workdir/$m" && umount -l "$workdir/$m" || true
  done
}
cleanup() {
  umount_all
  if [[ $keep == 0 ]]; then rm -rf "$workdir"; fi
}
[[ -e $workdir ]] && { umount_all; rm -rf "$workdir"; }
mkdir -p "$workdir"
trap cleanup EXIT
tar -C "$workdir" -xf "$cache"
cp /etc/resolv.conf "$workdir/etc/resolv.conf"
# A clean clone of the commit, as CI makes it (git is not in the minimal root;
# the host clones, CI's own steps run inside).
git clone -q --no-local "$repo" "$workdir/work/peeploc"
git -C "$workdir/work/peeploc" checkout -q "$commit"
mount -t proc proc "$workdir/proc"
mount --rbind /sys "$workdir/sys"
mount --bind /dev "$workdir/dev"
mount -t devpts devpts "$workdir/dev/pts" -o newinstance,ptmxmode=0666 || true
mount -t tmpfs tmpfs "$workdir/dev/shm"

log=$workdir.log
echo "fresh-root-ci: CI=true bash .ci/run at ${commit:0:12} in $workdir (log $log)"
start=$(date +%s)
status=0
chroot "$workdir" /usr/bin/env -i HOME=/root TERM=dumb LANG=C.UTF-8 \
  PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin CI=true \
  ${PEEPLOC_FUZZ_SECONDS:+PEEPLOC_FUZZ_SECONDS=$PEEPLOC_FUZZ_SECONDS} \
  ${PEEPLOC_JOBS:+PEEPLOC_JOBS=$PEEPLOC_JOBS} \
  ${PEEPLOC_ASAN_EXCLUDE+PEEPLOC_ASAN_EXCLUDE=$PEEPLOC_ASAN_EXCLUDE} \
  bash -c 'cd /work/peeploc && bash .ci/run' </dev/null >"$log" 2>&1 || status=$?
elapsed=$(( $(date +%s) - start ))
grep -E '^== tier .* passed|^== CI finished' "$log" || true
if [[ $status -ne 0 ]]; then
  echo "fresh-root-ci: .ci/run FAILED (status $status) after $elapsed s; last lines of $log:" >&2
  tail -n 40 "$log" >&2
else
  echo "fresh-root-ci: .ci/run passed in $elapsed s on a fresh minimal Debian 12 root"
fi
exit "$status"
