#!/usr/bin/env bash
# Runs one command inside User-Mode Linux, where the kernel has SocketCAN (the host's has
# none), with vcan0 and vcan1 up (CAN FD MTU). Exits with the command's exit status.
#
#   run-in-uml.sh [--workdir DIR] [--timeout SECONDS] [--] command [args...]
#
# The guest boots with the host's / as its read-only root, so host binaries run as they
# are. DIR (default ./uml-work; must be writable) is mounted read-write at the same path:
# it holds the init script, UML's files (uml_dir, TMPDIR) and out/: the command's stdout,
# stderr and exit code. The output goes to files, not the slow UML console, and is
# copied to this script's stdout/stderr at the end. See docs/hal.md.
set -euo pipefail

workdir="$PWD/uml-work"
timeout_s=60
while [ $# -gt 0 ]; do
  case "$1" in
    --workdir) workdir="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --) shift; break ;;
    -*) echo "run-in-uml: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || { echo "usage: run-in-uml.sh [--workdir DIR] [--timeout S] command [args...]" >&2; exit 2; }

uml=$(command -v linux.uml || true)
busybox=$(command -v busybox || echo /bin/busybox)
[ -n "$uml" ] || { echo "run-in-uml: linux.uml not found (package user-mode-linux)" >&2; exit 2; }
release=$(ls /usr/lib/uml/modules 2>/dev/null | head -n 1)
[ -n "$release" ] || { echo "run-in-uml: no UML kernel modules in /usr/lib/uml/modules" >&2; exit 2; }

mkdir -p "$workdir"
workdir=$(cd "$workdir" && pwd)
out="$workdir/out"
rm -rf "$out" "$workdir/uml"
mkdir -p "$out" "$workdir/uml" "$workdir/tmp"

# The command, quoted for the guest's shell; run in the caller's folder.
cmd=$(printf '%q ' "$@")
cwd=$(pwd)
mods=/usr/lib/uml/modules/$release/kernel
init="$workdir/init.sh"
cat > "$init" <<INIT
#!/bin/sh
# PID 1 of the guest (written by run-in-uml.sh). It must never exit: it powers off.
bb=$busybox
\$bb mount -t proc proc /proc
\$bb mount -t sysfs sysfs /sys
for d in /tmp /run /dev/shm; do \$bb mount -t tmpfs tmpfs \$d; done
\$bb mount -t hostfs -o $workdir hostfs $workdir
setup() {
  for m in net/can/can net/can/can-raw net/can/can-bcm net/can/can-gw \
           drivers/net/can/dev/can-dev drivers/net/can/vcan drivers/net/can/vxcan; do
    \$bb insmod $mods/\$m.ko || return 1
  done
  for i in vcan0 vcan1; do
    \$bb ip link add dev \$i type vcan && \$bb ip link set \$i mtu 72 && \$bb ip link set up \$i || return 1
  done
}
if setup > $out/setup.log 2>&1; then
  cd $(printf '%q' "$cwd")
  export PATH=/usr/local/bin:/usr/bin:/bin HOME=/tmp TMPDIR=/tmp BUSRANGE_REQUIRE_CAN=1
  $cmd > $out/stdout 2> $out/stderr < /dev/null
  rc=\$?
else
  rc=125
fi
echo \$rc > $out/exitcode
echo \$rc > /proc/exitcode
\$bb poweroff -f
INIT
chmod +x "$init"

start=$(date +%s.%N)
set +e
# UML keeps guest RAM in a file under TMPDIR, mapped executable: a work folder, not /dev/shm.
TMPDIR="$workdir/tmp" timeout -k 10 "$timeout_s" "$uml" mem=512M root=/dev/root rootfstype=hostfs \
  rootflags=/ ro init="$init" con=null ssl=null con0=null,fd:1 loglevel=3 pty.legacy_count=0 \
  uml_dir="$workdir/uml" umid="busrange-$$" < /dev/null > "$workdir/console.log" 2>&1
uml_rc=$?  # kept for the message below
set -e
end=$(date +%s.%N)

[ -f "$out/stdout" ] && cat "$out/stdout"
[ -f "$out/stderr" ] && cat "$out/stderr" >&2
# The exit-code file is the record: linux.uml itself has been seen to abort after the
# command had finished.
if [ -f "$out/exitcode" ]; then
  rc=$(cat "$out/exitcode")
  if [ "$rc" = 125 ]; then
    echo "run-in-uml: setting up CAN in the guest failed:" >&2
    cat "$out/setup.log" >&2
  fi
  echo "run-in-uml: exit $rc, $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s in UML" >&2
  exit "$rc"
fi
# init died before it could set anything up: UML itself cannot run programs on this
# host (see docs/hal.md, "Known problem"). Exit 77, which ctest reports as skipped.
if [ ! -f "$out/setup.log" ] && grep -q "Attempted to kill init" "$workdir/console.log"; then
  echo "run-in-uml: UML cannot run on this host: the guest's init crashed before setup:" >&2
  grep -E "segfault|Kernel panic" "$workdir/console.log" | head -n 3 >&2
  exit 77
fi
echo "run-in-uml: no exit code from the guest (linux.uml exit $uml_rc; 124 = timeout); console:" >&2
tail -n 30 "$workdir/console.log" >&2
exit 1
