#!/usr/bin/env bash
# The comparer's own test (ctest hil_compare_selftest; no VM): busrange-ecu --replay of 30 s of
# the dyno log in virtual time, then compare_outputs.py --self-test on it: the reference against
# itself passes, and each perturbation (a value off, the outputs late, two frames swapped, frames
# missing, a bad checksum, a value out of its DBC range) fails.
#
#   compare_selftest.sh BUSRANGE_ECU WORKDIR    (exit 0 pass, 1 fail, 2 bad command line)
set -euo pipefail
[ $# = 2 ] && [ -x "$1" ] || { echo "usage: compare_selftest.sh BUSRANGE_ECU WORKDIR" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
name=compare_selftest seconds=30
source "$here/hil_lib.sh"
ecu=$1 work=$2
mkdir -p "$work"
hil_excerpt "$work/excerpt.log"
"$ecu" --replay "$work/excerpt.log" --out "$work/virt.log" > /dev/null
/usr/bin/python3 "$here/compare_outputs.py" --dbc "$hil_src/dbc/busrange.dbc" --self-test \
  --virtual "$work/virt.log" --excerpt "$work/excerpt.log"
