#!/usr/bin/env bash
# Installs what busrange needs to build, run and test on Debian 12, then fetches the kernel
# for the hardware-in-the-loop VM tests into build/vm-kernel (tools/fetch-vm-kernel.sh).
#
#   tools/setup-debian.sh          as root, or as a user who may use sudo (it asks sudo
#   sudo tools/setup-debian.sh     for apt only); a minimal Debian 12 has no sudo: run it as root
#
# Safe on a workstation: it installs only packages that remove or replace nothing already
# installed, and no kernel, initramfs generator or boot loader. It checks the plan with
# `apt-get -s` first and stops with exit 1, changing nothing, if apt would remove a package
# (e.g. one that conflicts with an installed one) or touch the boot setup; the install itself
# runs with --no-remove. The VM's kernel is Debian's linux-image package unpacked in the
# build folder (as the checkout's owner), never installed. Idempotent: a second run
# installs and downloads nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
packages=(
  build-essential cmake ninja-build pkg-config git clang libclang-rt-14-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libtomlplusplus-dev zlib1g-dev
  python3 python3-can python3-canmatrix gnuplot-nox
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
  user-mode-linux busybox-static can-utils
  qemu-system-x86
)
say() { echo "setup: $*" >&2; }

if [ ! -r /etc/debian_version ] || ! command -v apt-get >/dev/null; then
  say "this script is for Debian 12 (apt-get); install the packages above by other means"; exit 1
fi
case "$(cat /etc/debian_version)" in
  12*|bookworm*) ;;
  *) say "note: written for Debian 12; this is Debian $(cat /etc/debian_version): the package names may differ" ;;
esac

# Root for apt: this script as root, else sudo if there is one.
as_root=()
need_root() {
  [ "$(id -u)" -eq 0 ] && return 0
  if command -v sudo >/dev/null; then as_root=(sudo); return 0; fi
  say "installing packages needs root, and you are $(id -un) with no sudo (a minimal Debian 12"
  say "has none). Run this script as root: su -c '$repo/tools/setup-debian.sh'"
  exit 1
}

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
missing=()
for p in "${packages[@]}"; do installed "$p" || missing+=("$p"); done

if [ ${#missing[@]} -gt 0 ]; then
  need_root
  say "missing: ${missing[*]}"
  say "updating apt's package lists"
  "${as_root[@]}" apt-get update -qq

  # The plan first (a simulation: changes nothing). Stop if it removes anything or touches
  # the kernel, the initramfs or the boot loader.
  if ! plan=$(LC_ALL=C apt-get -s install --no-install-recommends "${missing[@]}" 2>&1); then
    say "apt cannot install these packages here; nothing was changed. apt says:"
    echo "$plan" | grep -v '^\(Inst\|Conf\) ' >&2
    exit 1
  fi
  removed=$(echo "$plan" | awk '$1 == "Remv" { print $2 }')
  if [ -n "$removed" ]; then
    say "STOP, nothing was changed: to install the missing packages, apt would REMOVE these"
    say "installed ones: $(echo $removed)"
    say "This script never removes or replaces a package. Install the missing ones yourself if"
    say "you accept that (apt-get install --no-install-recommends ...), or use a container or VM."
    exit 1
  fi
  boot=$(echo "$plan" | awk '$1 == "Inst" && $2 ~ /^(linux-image-|linux-initramfs-tool|initramfs-tools|tiny-initramfs|dracut|grub|shim|systemd-boot)/ { print $2 }')
  if [ -n "$boot" ]; then
    say "STOP, nothing was changed: the missing packages would pull in $(echo $boot),"
    say "which changes how this machine boots. Install them yourself if you accept that."
    exit 1
  fi
  upgraded=$(echo "$plan" | awk '$1 == "Inst" && $3 ~ /^\[/ { print $2 }')
  new=$(echo "$plan" | awk '$1 == "Inst" && $3 !~ /^\[/' | wc -l)
  mb=$(LC_ALL=C apt-get -qq --print-uris install --no-install-recommends "${missing[@]}" 2>/dev/null |
         awk '{ s += $3 } END { printf "%.1f", s / 1e6 }')
  say "installing ${missing[*]}: with their dependencies $new packages, $mb MB to download"
  [ -z "$upgraded" ] || say "apt also upgrades (newer versions the new packages need): $(echo $upgraded)"
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y -qq --no-install-recommends --no-remove "${missing[@]}"
fi
say "all packages present"

# The VM's kernel, unpacked into build/vm-kernel by the checkout's owner (so that build/
# stays theirs when this runs through sudo). Cached: nothing is downloaded when it is there.
fetch=(bash "$repo/tools/fetch-vm-kernel.sh")
owner=$(stat -c %U "$repo")
if [ "$(id -u)" -eq 0 ] && [ "$owner" != root ] && [ "$owner" != UNKNOWN ]; then
  fetch=(runuser -u "$owner" -- "${fetch[@]}")
fi
rc=0
"${fetch[@]}" || rc=$?
if [ "$rc" = 77 ]; then  # no package lists, or they are out of date: update them once
  need_root
  say "updating apt's package lists for the kernel package"
  "${as_root[@]}" apt-get update -qq
  rc=0
  "${fetch[@]}" || rc=$?
fi
if [ "$rc" != 0 ]; then
  say "fetching the VM's kernel failed (above); the hil tests will skip without it"
  exit 1
fi
say "done"
