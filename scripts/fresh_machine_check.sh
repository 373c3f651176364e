#!/usr/bin/env bash
# The fresh-root check: does the README work on a Debian 12 machine with nothing installed?
#
# Builds a minimal Debian 12 (bookworm) root with debootstrap (--variant=minbase: no compiler,
# no cmake, no libraries), copies a clean clone of this repository's HEAD into it (committed
# work only), and runs each of the README's two commands there as root, each in its own new
# root from nothing installed (a newcomer may start with either). Prints pass/fail and the wall
# time of each, and keeps the logs.
#
#   sudo bash scripts/fresh_machine_check.sh            # about 30-40 min on 2 cores
#   FRESH_COMMANDS=2 ...                                 # only the second command (or "1")
#
# The minbase root is downloaded once and cached as a tarball ($FRESH_CACHE), so a rerun starts
# from the same empty root without the download. Needs root (debootstrap, chroot, mounts) and
# the Debian archive (deb.debian.org, or $DEBIAN_MIRROR).
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$PWD
ROOT=${FRESH_ROOT:-/var/tmp/bedwave-fresh-root}
CACHE=${FRESH_CACHE:-/var/tmp/bedwave-bookworm-minbase.tar.gz}
MIRROR=${DEBIAN_MIRROR:-http://deb.debian.org/debian}
LOGS=${FRESH_LOGS:-/var/tmp/bedwave-fresh-logs}
[ "$(id -u)" -eq 0 ] || { echo "fresh_machine_check: run as root (debootstrap, chroot)" >&2; exit 2; }

# The README's two commands: the first two indented `bash scripts/...` lines of README.md.
mapfile -t CMDS < <(grep -E '^    bash scripts/' README.md | head -2 | sed -E 's/^    //; s/ +#.*$//')
[ ${#CMDS[@]} -eq 2 ] || { echo "fresh_machine_check: README.md has no two commands" >&2; exit 2; }

unmount_all() {
  for m in dev/pts dev/shm dev proc sys; do
    mountpoint -q "$ROOT/$m" 2>/dev/null && umount -l "$ROOT/$m" || true
  done
}
trap unmount_all EXIT

command -v debootstrap >/dev/null || {
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null
}
mkdir -p "$LOGS"
if [ ! -f "$CACHE" ]; then
  t0=$(date +%s)
  rm -rf "$ROOT" && mkdir -p "$ROOT"
  debootstrap --variant=minbase bookworm "$ROOT" "$MIRROR" >"$LOGS/debootstrap.log" 2>&1
  tar -czf "$CACHE" -C "$ROOT" .
  echo "debootstrap: minbase bookworm in $(( $(date +%s) - t0 )) s (cached in $CACHE)"
fi

# A new empty root from the cached minbase, with a clean clone: HEAD as committed, no build
# directories, no local changes.
prepare_root() {
  unmount_all
  rm -rf "$ROOT"
  mkdir -p "$ROOT"
  tar -xzf "$CACHE" -C "$ROOT"
  cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
  mount -t proc proc "$ROOT/proc"
  mount -t sysfs sys "$ROOT/sys"
  mount --bind /dev "$ROOT/dev"
  mount --bind /dev/pts "$ROOT/dev/pts"
  if mountpoint -q /dev/shm; then mount --bind /dev/shm "$ROOT/dev/shm"; fi
  git clone -q --no-local "$REPO" "$ROOT/root/bedwave"
}
t0=$(date +%s)
echo "clone: $(git -C "$REPO" log -1 --format='%h %s')"
status=0
for n in ${FRESH_COMMANDS:-1 2}; do
  i=$((n - 1))
  cmd=${CMDS[$i]}
  prepare_root
  log="$LOGS/command_$((i + 1)).log"
  s=$(date +%s)
  set +e
  chroot "$ROOT" /usr/bin/env -i HOME=/root TERM=dumb LANG=C.UTF-8 \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    /bin/bash -c "cd /root/bedwave && $cmd" >"$log" 2>&1
  rc=$?
  set -e
  dt=$(( $(date +%s) - s ))
  if [ $rc -eq 0 ]; then verdict=PASS; else verdict="FAIL (exit $rc)"; status=1; fi
  printf '%-32s %-14s %4d min %02d s   log: %s\n' "$cmd" "$verdict" $((dt / 60)) $((dt % 60)) "$log"
  if [ $rc -ne 0 ]; then tail -20 "$log" | sed 's/^/    | /'; fi
done
echo "fresh_machine_check: $([ $status -eq 0 ] && echo PASS || echo FAIL) (total $(( $(date +%s) - t0 )) s)"
exit $status
