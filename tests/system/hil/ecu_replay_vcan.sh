#!/usr/bin/env bash
# Hardware-in-the-loop replay of the firmware through a real SocketCAN interface (ctest
# ecu_replay_vcan, label hil; docs/hal.md "HIL replay of the firmware").
#
#   ecu_replay_vcan.sh --ecu BUSRANGE_ECU --workdir DIR [--seconds S] [--timeout S] [--share DIR]...
#                      [--kernel VMLINUZ [--moddir DIR]]
#
# --kernel and --moddir go to run-in-vm.sh; without them it takes the kernel that
# tools/fetch-vm-kernel.sh unpacked into build/vm-kernel (or $BUSRANGE_VM_KERNEL_DIR), else /boot's.
#
# On the host: cuts the first S seconds (default 30) of data/logs/dyno_seed1.log.gz into
# DIR/excerpt.log, then boots one VM (tests/system/hil/vm/run-in-vm.sh) that runs this script with
# --inside: candump -L vcan0 records the bus, busrange-ecu --can vcan0 --json runs the 10 ms
# task, canplayer -I replays the excerpt onto vcan0 at its own pace, then busrange-ecu gets
# SIGTERM. Back on the host the recorded bus is split into the input frames and the Est_*
# frames (from 0.5 s after the first input to the last: before and after, the inputs are
# missing on purpose) and tests/system/replay/check_outputs.py checks the Est_* frames against the
# plant's truth with real-time tolerances. Exit 0 pass, 1 fail, 77 the VM could not boot.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../../.." && pwd)

if [ "${1:-}" = "--inside" ]; then
  # Inside the VM: $2 the ECU binary, $3 the work folder (read-write share).
  set +e
  ecu=$2 work=$3
  cd /tmp
  candump -L vcan0 > /tmp/bus.log 2> /tmp/candump.err &
  dump=$!
  sleep 0.3
  "$ecu" --can vcan0 --json > /tmp/ecu.json 2> /tmp/ecu.err &
  pid=$!
  sleep 1
  t0=$(date +%s.%N)
  canplayer -I "$work/excerpt.log" vcan0=can0
  play_rc=$?
  t1=$(date +%s.%N)
  sleep 0.3
  kill -TERM "$pid"
  wait "$pid"
  ecu_rc=$?
  sleep 0.2
  kill -INT "$dump"
  wait "$dump" || true
  echo "play_rc=$play_rc ecu_rc=$ecu_rc play_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')" > "$work/inside.txt"
  cp /tmp/bus.log /tmp/ecu.json /tmp/ecu.err /tmp/candump.err "$work/"
  [ "$play_rc" = 0 ] && [ "$ecu_rc" = 0 ]
  exit $?
fi

ecu="" workdir="" seconds=30 timeout_s=150 shares=() vm_kernel=()
while [ $# -gt 0 ]; do
  case "$1" in
    --ecu) ecu="$2"; shift 2 ;;
    --workdir) workdir="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --share) shares+=(--share "$2"); shift 2 ;;
    --kernel|--moddir) vm_kernel+=("$1" "$2"); shift 2 ;;
    *) echo "ecu_replay_vcan: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -x "$ecu" ] && [ -n "$workdir" ] || { echo "usage: ecu_replay_vcan.sh --ecu BUSRANGE_ECU --workdir DIR [--seconds S]" >&2; exit 2; }
ecu=$(cd "$(dirname "$ecu")" && pwd)/$(basename "$ecu")
# Everything in DIR/vm: run-in-vm.sh shares that folder read-write at its own path.
mkdir -p "$workdir/vm"
workdir=$(cd "$workdir/vm" && pwd)
rm -f "$workdir"/{excerpt.log,bus.log,in.log,est.log,epoch,ecu.json,ecu.err,candump.err,inside.txt,check.txt}

start=$(date +%s.%N)
# The first S seconds of the dyno log (its clock starts at 1700000000.01).
{ zcat "$src/data/logs/dyno_seed1.log.gz" || true; } |  # zcat gets SIGPIPE when awk is done
  awk -v end="$seconds" '{ t = substr($1, 2, length($1) - 2) - 1700000000; if (t > end) exit; print }' \
  > "$workdir/excerpt.log"
n_excerpt=$(wc -l < "$workdir/excerpt.log")

set +e
"$src/tests/system/hil/vm/run-in-vm.sh" --workdir "$workdir" --timeout "$timeout_s" \
  "${vm_kernel[@]}" --share "$src" "${shares[@]}" -- \
  /bin/bash "$here/ecu_replay_vcan.sh" --inside "$ecu" "$workdir"
rc=$?
set -e
[ "$rc" = 77 ] && exit 77
cat "$workdir/inside.txt" 2>/dev/null || true
[ -s "$workdir/ecu.err" ] && { echo "busrange-ecu stderr:"; cat "$workdir/ecu.err"; }
[ -f "$workdir/ecu.json" ] && cat "$workdir/ecu.json"
if [ "$rc" != 0 ]; then
  echo "FAIL: the run in the VM exited $rc (canplayer or busrange-ecu, see above)"
  exit 1
fi

# Split the bus: input frames (everything not sent by the Estimator node, source address 0x80: 0x18FF2n80) and the Est_* frames
# between 0.5 s after the first input and the last input. The wall time of the truth's t = 0
# is the first input's receive time minus its log time.
awk -v in_log="$workdir/in.log" -v est_log="$workdir/est.log" -v epoch_file="$workdir/epoch" -v first_log_t=0.01 '
  { t = substr($1, 2, length($1) - 2) + 0; split($3, p, "#"); id = p[1] }
  id ~ /^18FF2[0-9A-F]80$/ { est[++ne] = $0; et[ne] = t; next }
  { if (!ni) first = t; last = t; ni++; print > in_log }
  END {
    printf "%.6f\n", first - first_log_t > epoch_file
    for (i = 1; i <= ne; i++) if (et[i] >= first + 0.5 && et[i] <= last) print est[i] > est_log
  }' "$workdir/bus.log"
n_in=$(wc -l < "$workdir/in.log")
n_est=$(wc -l < "$workdir/est.log")
echo "frames: $n_excerpt in the excerpt, $n_in received on vcan0, $n_est Est_* checked"
fail=0
if [ "$n_in" != "$n_excerpt" ]; then echo "FAIL: $n_excerpt frames replayed, $n_in on the bus"; fail=1; fi

received=$(sed -n 's/.*"frames_received": \([0-9]*\).*/\1/p' "$workdir/ecu.json")
send_errors=$(sed -n 's/.*"send_errors": \([0-9]*\).*/\1/p' "$workdir/ecu.json")
echo "busrange-ecu: ${received:-?} frames received, ${send_errors:-?} send errors"
if [ "${received:-0}" != "$n_excerpt" ] || [ "${send_errors:-1}" != 0 ]; then
  echo "FAIL: busrange-ecu received ${received:-?} of $n_excerpt frames, ${send_errors:-?} send errors"; fail=1
fi

# Overruns: the task counts ticks longer than 10 ms; in an emulated VM there are some, but
# they must stay a small share of the ticks (about 100 a second).
overruns=$(sed -n 's/.*"overrun_count": \([0-9]*\).*/\1/p' "$workdir/ecu.json")
wall=$(sed -n 's/.*"wall_s": \([0-9.]*\).*/\1/p' "$workdir/ecu.json")
echo "overruns: ${overruns:-?} in ${wall:-?} s"
if [ -z "$overruns" ] || [ -z "$wall" ] || awk -v o="$overruns" -v w="$wall" 'BEGIN { exit !(o > 0.10 * 100 * w) }'; then
  echo "FAIL: overrun count missing or more than 10 % of the ticks"; fail=1
fi

/usr/bin/python3 "$src/tests/system/replay/check_outputs.py" --dbc "$src/dbc/busrange.dbc" --out "$workdir/est.log" \
  --truth "$src/data/logs/dyno_seed1_truth.csv" --epoch "$(cat "$workdir/epoch")" --timing-tol 0.5 \
  --soc-pp 1.5 --energy-tol 0.05 --distance-tol 0.05 --clean --stale-tol 0.05 > "$workdir/check.txt" 2>&1 || fail=1
grep -v "is not supported$" "$workdir/check.txt" || true  # canmatrix's notes on formats it lacks
end=$(date +%s.%N)
echo "ecu_replay_vcan: $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s wall, $([ $fail = 0 ] && echo pass || echo FAIL)"
exit $fail
