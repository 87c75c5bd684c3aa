#!/usr/bin/env bash
# Runs the model self-test on the host and, under QEMU, on the ECU image (the Cortex-M4F
# on mps2-an386 unless a third argument names the machine: mps2-an385 for the M3); the two
# hashes of the outputs must be equal. Exit 77 (skip) if there is no image.
set -u
host_exe=$1 image=$2 machine=${3:-mps2-an386}
if [ ! -f "$image" ] || ! command -v qemu-system-arm >/dev/null; then
  echo "skip: no ECU image at $image (build the arm-m4f or arm-m3 preset first) or no qemu-system-arm"
  exit 77
fi
host=$("$host_exe") || { echo "host self-test failed"; exit 1; }
ecu=$(timeout -k 5 60 qemu-system-arm -M "$machine" -display none -monitor none -serial none \
      -chardev stdio,id=sh0 -semihosting-config enable=on,target=native,chardev=sh0 \
      -kernel "$image" </dev/null) || { echo "ECU image failed (exit $?): $ecu"; exit 1; }
echo "host: $host"
echo "ecu:  $ecu"
[ "$host" = "$ecu" ] || { echo "results differ between host and ECU"; exit 1; }
