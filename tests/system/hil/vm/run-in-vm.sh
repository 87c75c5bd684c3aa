#!/usr/bin/env bash
# Runs one command inside a QEMU virtual machine (x86_64, TCG: no KVM needed) booting
# Debian's own kernel, which has SocketCAN (the host's has none), with vcan0 and vcan1 up
# (CAN FD MTU). Exits with the command's exit status.
#
#   run-in-vm.sh [--workdir DIR] [--timeout SECONDS] [--kernel VMLINUZ [--moddir DIR]]
#                [--share DIR]... [--] command [args...]
#
# The kernel: --kernel (its modules in --moddir, else in ROOT/lib/modules/<release> when
# VMLINUZ is ROOT/boot/vmlinuz-<release>, else in /lib/modules/<release>); without it the
# newest kernel with vcan that tools/fetch-vm-kernel.sh unpacked into $BUSRANGE_VM_KERNEL_DIR
# (default build/vm-kernel in the checkout), else the newest /boot/vmlinuz-* with vcan in
# /lib/modules. Nothing is installed on the host for it.
#
# The guest's root is the host's / shared read-only over virtio-9p, so host binaries
# (tests, can-utils, bash) run as they are. DIR (default ./vm-work) is shared read-write
# and mounted at the same path inside. Each --share DIR is shared read-only at its own
# path, mounted after the guest's tmpfs on /tmp, /run and /dev/shm, so that a checkout or
# build folder under /tmp stays visible (CI may clone there). The work folder holds the initramfs built here (static busybox,
# the kernel modules, an init script), the console log and out/: the command's stdout,
# stderr, exit code and timings. See docs/hal.md ("Running in a VM").
#
# Exit status: the command's; 125 setting up CAN in the guest failed (out/setup.log);
# 77 the VM could not boot at all (no qemu-system-x86_64, no usable kernel found, or the
# guest's init never started): ctest reports that as skipped; 2 bad command line (also a
# --kernel/--moddir without vcan or modules.dep); 1 anything else (e.g. the command did not
# finish within the timeout).
set -euo pipefail

workdir="$PWD/vm-work"
timeout_s=300
kernel=""
moddir=""
shares=()
while [ $# -gt 0 ]; do
  case "$1" in
    --workdir) workdir="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --kernel) kernel="$2"; shift 2 ;;
    --moddir) moddir="$2"; shift 2 ;;
    --share) shares+=("$(cd "$2" && pwd)"); shift 2 ;;
    --) shift; break ;;
    -*) echo "run-in-vm: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || { echo "usage: run-in-vm.sh [--workdir DIR] [--timeout S] [--kernel F [--moddir D]] [--share D]... command [args...]" >&2; exit 2; }
[ -z "$moddir" ] || [ -n "$kernel" ] || { echo "run-in-vm: --moddir needs --kernel" >&2; exit 2; }
repo=$(cd "$(dirname "$0")/../../../.." && pwd)

skip() { echo "run-in-vm: cannot boot a VM: $*" >&2; exit 77; }

qemu=$(command -v qemu-system-x86_64 || true)
[ -n "$qemu" ] || skip "qemu-system-x86_64 not found (package qemu-system-x86)"
busybox=""
for b in /bin/busybox /usr/bin/busybox; do
  if [ -x "$b" ] && ! ldd "$b" >/dev/null 2>&1; then busybox=$b; break; fi
done
[ -n "$busybox" ] || skip "no static busybox (package busybox-static)"

# The kernel and its modules folder (see the top).
usable() {  # $1 vmlinuz, $2 its modules folder
  [ -r "$1" ] && [ -f "$2/kernel/drivers/net/can/vcan.ko" ] && [ -f "$2/modules.dep" ]
}
kernel_dir=${BUSRANGE_VM_KERNEL_DIR:-$repo/build/vm-kernel}
if [ -n "$kernel" ]; then
  release=${kernel##*/vmlinuz-}
  if [ -z "$moddir" ]; then
    moddir=/lib/modules/$release
    case "$kernel" in */boot/vmlinuz-*)
      [ -d "${kernel%/boot/vmlinuz-*}/lib/modules/$release" ] && moddir=${kernel%/boot/vmlinuz-*}/lib/modules/$release ;;
    esac
  fi
  usable "$kernel" "$moddir" || {
    echo "run-in-vm: --kernel $kernel: not readable, or $moddir lacks modules.dep or kernel/drivers/net/can/vcan.ko" >&2
    exit 2; }
else
  # Each folder in $kernel_dir is a root as dpkg-deb -x unpacked it; / last (/boot).
  mapfile -t roots < <(ls -1d "$kernel_dir"/*/ 2>/dev/null | sort -V -r)
  roots+=(/)
  for root in "${roots[@]}"; do
    root=${root%/}
    mapfile -t ks < <(ls -1 "$root"/boot/vmlinuz-* 2>/dev/null | sort -V -r)
    for k in "${ks[@]}"; do
      r=${k##*/vmlinuz-}
      if usable "$k" "$root/lib/modules/$r"; then kernel=$k moddir=$root/lib/modules/$r; break 2; fi
    done
  done
  [ -n "$kernel" ] || skip "no kernel with vcan, neither unpacked in $kernel_dir nor in /boot
  (with vcan.ko and modules.dep in /lib/modules). Run tools/fetch-vm-kernel.sh: it downloads
  Debian's linux-image-*-amd64 (about 71 MB) and unpacks it there, as any user, installing
  nothing. Or pass --kernel VMLINUZ [--moddir DIR]."
  release=${kernel##*/vmlinuz-}
fi
echo "run-in-vm: kernel $kernel, modules $moddir" >&2

mkdir -p "$workdir"
workdir=$(cd "$workdir" && pwd)
out="$workdir/out"
rm -rf "$out" "$workdir/initramfs" "$workdir/initramfs.cpio" "$workdir/console.log"
mkdir -p "$out" "$workdir/initramfs"/{bin,dev,proc,sys,newroot,modules}

# Modules in load order (modules.dep lists every dependency; the last is loaded first).
# virtio-pci and 9p for the shared folders, then CAN. Built-in ones (=y) are not listed.
order=()
add_module() {  # $1: path relative to $moddir, e.g. kernel/net/can/can.ko
  local m=$1 line deps d i
  for d in "${order[@]}"; do [ "$d" = "$m" ] && return 0; done
  line=$(grep -m1 "^$m:" "$moddir/modules.dep") || { echo "run-in-vm: $m not in modules.dep" >&2; return 1; }
  read -r -a deps <<< "${line#*:}"
  for ((i = ${#deps[@]} - 1; i >= 0; i--)); do add_module "${deps[i]}"; done
  order+=("$m")
}
wanted=(drivers/virtio/virtio_pci net/9p/9pnet_virtio fs/9p/9p
        net/can/can net/can/can-raw net/can/can-bcm net/can/can-gw
        drivers/net/can/dev/can-dev drivers/net/can/vcan drivers/net/can/vxcan)
for w in "${wanted[@]}"; do
  f=kernel/$w.ko
  if [ -f "$moddir/$f" ]; then add_module "$f" || skip "module dependencies of $w"
  elif ! grep -q "/${w##*/}.ko\$" "$moddir/modules.builtin" 2>/dev/null; then
    skip "$moddir has neither $f nor it built in"
  fi
done
insmods=""
for m in "${order[@]}"; do
  n=$(basename "$m")
  case "$n" in *.ko) cp "$moddir/$m" "$workdir/initramfs/modules/$n" ;;
    *) skip "compressed module $m (busybox insmod needs plain .ko)" ;; esac
  insmods+=" $n"
done
cp "$busybox" "$workdir/initramfs/bin/busybox"

# The command, run by the host's /bin/sh inside the chroot, in the caller's folder.
cwd=$(pwd)
{
  echo "cd $(printf '%q' "$cwd") || exit 126"
  echo "export PATH=/usr/local/bin:/usr/bin:/bin HOME=/tmp TMPDIR=/tmp LANG=C.UTF-8 BUSRANGE_REQUIRE_CAN=1"
  echo "exec $(printf '%q ' "$@") > $(printf '%q' "$out/stdout") 2> $(printf '%q' "$out/stderr") < /dev/null"
} > "$workdir/command.sh"

qwork=$(printf '%q' "$workdir")
share_mounts=""
share_args=()
for i in "${!shares[@]}"; do
  q=$(printf '%q' "${shares[$i]}")
  share_mounts+="mkdir -p /newroot$q; mount -t 9p -o trans=virtio,version=9p2000.L,ro,cache=loose,msize=512000 share$i /newroot$q || fail \"mounting $q over 9p failed\""$'\n'
  share_args+=(-virtfs "local,path=${shares[$i]},mount_tag=share$i,security_model=none,readonly=on,multidevs=remap")
done
cat > "$workdir/initramfs/init" <<INIT
#!/bin/busybox sh
# PID 1 of the guest (written by run-in-vm.sh). It must never exit: it powers off.
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
echo "busrange-init: started \$(cut -d' ' -f1 /proc/uptime)" > /dev/console
fail() { echo "busrange-init: \$*" > /dev/console; poweroff -f; }
for m in$insmods; do insmod /modules/\$m || fail "insmod \$m failed"; done
# The host's / read-only, the work folder read-write at its own path.
mount -t 9p -o trans=virtio,version=9p2000.L,ro,cache=loose,msize=512000 hostroot /newroot ||
  fail "mounting the host's / over 9p failed"
mount -t proc proc /newroot/proc
mount -t sysfs sysfs /newroot/sys
mount -t devtmpfs devtmpfs /newroot/dev
mkdir -p /newroot/dev/shm /newroot/dev/pts
mount -t devpts devpts /newroot/dev/pts
for d in /tmp /run /dev/shm; do mount -t tmpfs tmpfs /newroot\$d; done
ln -sf /proc/self/fd /newroot/dev/fd 2>/dev/null
# The --share folders (read-only), after the tmpfs so that /tmp/... paths stay visible.
$share_mounts# Last, so that a work folder under /tmp or /run is not hidden by the tmpfs.
mkdir -p /newroot$qwork
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 work /newroot$qwork ||
  fail "mounting $qwork over 9p failed"
out=/newroot$(printf '%q' "$out")
t_boot=\$(cut -d' ' -f1 /proc/uptime)
setup() {
  ip link set lo up
  for i in vcan0 vcan1; do
    ip link add dev \$i type vcan && ip link set \$i mtu 72 && ip link set up \$i || return 1
  done
  ip link show
}
if setup > \$out/setup.log 2>&1; then
  t_setup=\$(cut -d' ' -f1 /proc/uptime)
  chroot /newroot /bin/sh $qwork/command.sh
  rc=\$?
else
  t_setup=\$(cut -d' ' -f1 /proc/uptime)
  rc=125
fi
t_end=\$(cut -d' ' -f1 /proc/uptime)
echo "boot \$t_boot setup \$t_setup end \$t_end" > \$out/timing
echo \$rc > \$out/exitcode
sync
echo "busrange-init: command exit \$rc (guest uptime: boot \$t_boot s, command end \$t_end s)" > /dev/console
poweroff -f
INIT
chmod +x "$workdir/initramfs/init"
(cd "$workdir/initramfs" && find . | "$busybox" cpio -o -H newc 2>/dev/null > "$workdir/initramfs.cpio") ||
  skip "building the initramfs failed (busybox cpio)"

# TCG by default: on the build machines /dev/kvm can exist and still not work (a VM with
# accel=kvm hung before the kernel printed anything). BUSRANGE_VM_ACCEL=kvm to try it.
accel=${BUSRANGE_VM_ACCEL:-tcg}
start=$(date +%s.%N)
set +e
# One CPU; panic=-1 with -no-reboot makes a kernel panic end qemu at once.
timeout -k 10 "$timeout_s" "$qemu" -nodefaults -machine "pc,accel=$accel" -cpu max -smp 1 -m 512M \
  -kernel "$kernel" -initrd "$workdir/initramfs.cpio" \
  -append "console=ttyS0 loglevel=${BUSRANGE_VM_LOGLEVEL:-4} panic=-1 rdinit=/init mitigations=off tsc=reliable" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
  -virtfs "local,path=$workdir,mount_tag=work,security_model=none,multidevs=remap" \
  "${share_args[@]}" \
  -nographic -monitor none -serial "file:$workdir/console.log" -no-reboot \
  < /dev/null > "$workdir/qemu.log" 2>&1
qemu_rc=$?
set -e
end=$(date +%s.%N)
elapsed=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }')

[ -f "$out/stdout" ] && cat "$out/stdout"
[ -f "$out/stderr" ] && cat "$out/stderr" >&2
timing=""
[ -f "$out/timing" ] && timing=" (guest: $(cat "$out/timing"))"
if [ -f "$out/exitcode" ]; then
  rc=$(cat "$out/exitcode")
  if [ "$rc" = 125 ]; then
    echo "run-in-vm: setting up CAN in the guest failed:" >&2
    cat "$out/setup.log" >&2
  fi
  echo "run-in-vm: exit $rc, $elapsed s in the VM$timing" >&2
  exit "$rc"
fi
if ! grep -q "busrange-init: started" "$workdir/console.log" 2>/dev/null; then
  echo "run-in-vm: the VM did not boot to its init (qemu exit $qemu_rc; 124 = timeout) after $elapsed s:" >&2
  cat "$workdir/qemu.log" >&2
  tail -n 30 "$workdir/console.log" >&2 2>/dev/null
  exit 77
fi
echo "run-in-vm: no exit code from the guest (qemu exit $qemu_rc; 124 = timeout) after $elapsed s; console:" >&2
cat "$workdir/qemu.log" >&2
tail -n 30 "$workdir/console.log" >&2
exit 1
