#!/usr/bin/env bash
# The HIL suite with a CPU hog on each core of the host (ctest hil_under_load, label hil; issue
# 16): the QEMU VM then shares every core with a busy loop for the whole run. It runs, one after
# the other: the SocketCAN contract suite in the VM (--contract), ecu_replay_vcan.sh (clean,
# duplicated, reordered), ecu_flood_vcan.sh and ecu_sender_stops_vcan.sh, each asserting what it
# asserts without the hogs: only what load cannot break. Their figures (tick period p50/p99/max,
# timing offsets, each message's period, drops) are printed for docs/figures.md.
#
#   hil_under_load.sh --ecu BUSRANGE_ECU --workdir DIR [--contract TEST_HAL_CONTRACT] [--hogs N]
#                     [--seconds S] [--timeout S] [--share DIR]... [--kernel VMLINUZ [--moddir DIR]]
#
# --hogs N: busy loops (default: one per core, nproc); each is ended by its own PID at the end.
# --seconds: the replay's excerpt (default 20); the flood and the sender stop keep their own.
# Exit 0 all pass, 1 one failed, 2 bad command line, 77 the VM could not boot.
set -euo pipefail
name=hil_under_load
here=$(cd "$(dirname "$0")" && pwd)
seconds=20 timeout_s=300
contract="" hogs=$(nproc)
hil_option() {
  case "$1" in
    --contract) contract=$2 ;;
    --hogs) hogs=$2 ;;
    *) return 1 ;;
  esac
}
# shellcheck source=hil_lib.sh
source "$here/hil_lib.sh"
hil_parse_args "$@"
hil_setup
[[ "$hogs" =~ ^[0-9]+$ ]] || { echo "$name: --hogs takes a whole number" >&2; exit 2; }
[ -z "$contract" ] || [ -x "$contract" ] || { echo "$name: --contract $contract is not a program" >&2; exit 2; }

pids=()
stop_hogs() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done; }
trap stop_hogs EXIT
for ((i = 0; i < hogs; i++)); do
  ( while :; do :; done ) &
  pids+=($!)
done
echo "$name: $hogs CPU hogs (pids ${pids[*]}) on $(nproc) cores; load average $(cut -d' ' -f1-3 /proc/loadavg)"

common=("${shares[@]}" "${vm_kernel[@]}")
results=() fail=0 skipped=0
run() {  # NAME COMMAND...
  local n=$1 rc=0 t0
  shift
  t0=$(date +%s.%N)
  echo "=== $n"
  "$@" || rc=$?
  results+=("$n: $([ $rc = 0 ] && echo pass || { [ $rc = 77 ] && echo skipped || echo "FAIL (exit $rc)"; }), $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s, load average $(cut -d' ' -f1 /proc/loadavg)")
  if [ $rc = 77 ]; then skipped=1; elif [ $rc != 0 ]; then fail=1; fi
}
if [ -n "$contract" ]; then
  run contract "$here/vm/run-in-vm.sh" --workdir "$workdir/contract" --timeout "$timeout_s" \
    --share "$hil_src" "${common[@]}" -- "$contract" --gtest_filter='*socketcan*:SocketCanInterop.*' --gtest_brief=1
fi
run replay "$here/ecu_replay_vcan.sh" --ecu "$ecu" --workdir "$workdir/replay" --seconds "$seconds" \
  --timeout "$timeout_s" "${common[@]}"
run flood "$here/ecu_flood_vcan.sh" --ecu "$ecu" --workdir "$workdir/flood" --timeout "$timeout_s" "${common[@]}"
run sender_stops "$here/ecu_sender_stops_vcan.sh" --ecu "$ecu" --workdir "$workdir/sender-stops" \
  --timeout "$timeout_s" "${common[@]}"
stop_hogs
trap - EXIT
printf '%s\n' "${results[@]}"
echo "$name: $(hil_wall) s wall, $([ $fail = 0 ] && { [ $skipped = 0 ] && echo pass || echo skipped; } || echo FAIL)"
[ $fail = 0 ] || exit 1
[ $skipped = 0 ] || exit 77
exit 0
