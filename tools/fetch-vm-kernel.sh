#!/usr/bin/env bash
# Fetches Debian's kernel for the hardware-in-the-loop VM (tests/system/hil/vm/run-in-vm.sh)
# into the build folder, without installing it: nothing on the machine changes (no /boot,
# no initramfs generator, no bootloader hook). Works as an ordinary user; cached.
#
#   fetch-vm-kernel.sh [--dest DIR]
#
# DIR (default $BUSRANGE_VM_KERNEL_DIR, else build/vm-kernel in the checkout) gets one folder
# per kernel release, DIR/<release>/, holding the package's files as `dpkg-deb -x` unpacks
# them (boot/vmlinuz-<release>, lib/modules/<release>/...) plus modules.dep from depmod
# (the package does not ship it: its postinst makes it). The release is the one that
# Debian's metapackage linux-image-amd64 depends on (apt-cache, local: no network).
# If DIR already has that release, nothing is downloaded; after a download, other
# releases in DIR are removed. About 71 MB to download, 400 MB unpacked.
#
# Exit status: 0 a kernel is there; 77 none, and it could not be downloaded (no package lists,
# no network to Debian's mirror: the message says what to do; ctest's hil_vm_kernel reports
# it as skipped, and the VM tests then skip too); 1 any other failure.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
dest=${BUSRANGE_VM_KERNEL_DIR:-$repo/build/vm-kernel}
while [ $# -gt 0 ]; do
  case "$1" in
    --dest) dest="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fetch-vm-kernel: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done

say() { echo "fetch-vm-kernel: $*" >&2; }
# A complete tree: written to a temporary folder and renamed last, so a folder named after
# a release is complete.
complete() {  # $1: release
  [ -r "$dest/$1/boot/vmlinuz-$1" ] && [ -f "$dest/$1/lib/modules/$1/modules.dep" ] &&
    [ -f "$dest/$1/lib/modules/$1/kernel/drivers/net/can/vcan.ko" ]
}
cached() {  # the newest complete release in $dest, if any
  local d r ds
  mapfile -t ds < <(ls -1d "$dest"/*/ 2>/dev/null | sort -V -r)
  for d in "${ds[@]}"; do
    r=$(basename "$d")
    if complete "$r"; then echo "$r"; return 0; fi
  done
  return 1
}

# The release that linux-image-amd64 (the candidate version) depends on.
pkg=$(apt-cache show --no-all-versions linux-image-amd64 2>/dev/null |
        sed -n 's/^Depends:.*\(linux-image-[0-9][^ ,]*-amd64\).*/\1/p' | head -n 1) || true
if [ -z "$pkg" ]; then
  if r=$(cached); then
    say "apt knows no linux-image-amd64 (no package lists?); using the cached $r in $dest"
    exit 0
  fi
  say "apt knows no linux-image-amd64: its package lists are missing; run 'apt-get update' as root"
  say "(tools/setup-debian.sh does), then this script again"
  exit 77
fi
release=${pkg#linux-image-}
if complete "$release"; then
  say "$release already in $dest (nothing to download)"
  exit 0
fi

mkdir -p "$dest"
dest=$(cd "$dest" && pwd)
# Leftovers of a run that was killed (ctest's timeout kills without a trap).
find "$dest" -maxdepth 1 -name '.fetch-*' -mmin +60 -exec rm -rf {} + 2>/dev/null || true
tmp=$(mktemp -d "$dest/.fetch-$release.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
trap 'exit 130' INT TERM

# apt-get download checks the file against the signed package lists, as an install would.
# As root, apt would hand the download to its sandbox user _apt, which cannot write here.
apt_opts=()
[ "$(id -u)" -ne 0 ] || apt_opts=(-o APT::Sandbox::User=root)
size=$(apt-cache show --no-all-versions "$pkg" 2>/dev/null | sed -n 's/^Size: //p' | head -n 1) || true
say "downloading $pkg (Debian's kernel for the VM, $(( ${size:-0} / 1000000 )) MB) into $dest"
start=$(date +%s.%N)
if ! (cd "$tmp" && apt-get download -q "${apt_opts[@]}" "$pkg" >&2); then
  if [ "$(id -u)" -eq 0 ]; then
    say "download failed; updating apt's package lists once and retrying"
    apt-get update -qq >&2 || true
    pkg2=$(apt-cache show --no-all-versions linux-image-amd64 2>/dev/null |
             sed -n 's/^Depends:.*\(linux-image-[0-9][^ ,]*-amd64\).*/\1/p' | head -n 1) || true
    [ -n "$pkg2" ] && pkg=$pkg2 release=${pkg2#linux-image-}
    if complete "$release"; then say "$release already in $dest"; exit 0; fi
  fi
  if ! (cd "$tmp" && apt-get download -q "${apt_opts[@]}" "$pkg" >&2); then
    if r=$(cached); then
      say "downloading $pkg failed; keeping the cached $r"
      exit 0
    fi
    say "downloading $pkg failed (no network to Debian's mirror, or apt's package lists are"
    say "out of date: run 'apt-get update' as root, then this script again)"
    exit 77
  fi
fi
deb=$(ls "$tmp"/*.deb)
t_dl=$(date +%s.%N)
mb=$(( $(stat -c %s "$deb") / 1000000 ))
dpkg-deb -x "$deb" "$tmp/root"
rm -f "$deb"

moddir=$tmp/root/lib/modules/$release
[ -r "$tmp/root/boot/vmlinuz-$release" ] && [ -d "$moddir" ] ||
  { say "$pkg has no boot/vmlinuz-$release or lib/modules/$release"; exit 1; }
# dpkg-deb -x runs no maintainer script: make modules.dep as the package's postinst would.
if [ ! -f "$moddir/modules.dep" ]; then
  depmod=$(PATH=$PATH:/usr/sbin:/sbin command -v depmod || true)
  if [ -n "$depmod" ]; then
    "$depmod" -b "$tmp/root" "$release"
  elif busybox depmod --help >/dev/null 2>&1; then
    busybox depmod -b "$tmp/root" "$release"
  else
    say "no depmod to make modules.dep (package kmod, or busybox-static)"; exit 1
  fi
fi
[ -f "$moddir/kernel/drivers/net/can/vcan.ko" ] || { say "$pkg has no vcan module"; exit 1; }

# Rename last (-T: never into an existing folder, e.g. one a parallel run just finished).
[ ! -e "$dest/$release" ] || complete "$release" || rm -rf "$dest/$release"
if ! mv -T "$tmp/root" "$dest/$release" 2>/dev/null; then
  complete "$release" || { say "could not move the kernel to $dest/$release"; exit 1; }
fi
for d in "$dest"/*/; do
  r=$(basename "$d")
  [ "$r" = "$release" ] || { say "removing the older $r"; rm -rf "$dest/$r"; }
done
end=$(date +%s.%N)
say "$release in $dest/$release: $mb MB downloaded in $(awk -v a="$start" -v b="$t_dl" 'BEGIN { printf "%.0f", b - a }') s, unpacked in $(awk -v a="$t_dl" -v b="$end" 'BEGIN { printf "%.0f", b - a }') s ($(du -sm "$dest/$release" | cut -f1) MB)"
