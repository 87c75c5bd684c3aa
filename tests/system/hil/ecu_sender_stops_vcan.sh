#!/usr/bin/env bash
# A sender that stops, on vcan0 (ctest ecu_sender_stops_vcan, label hil; issue 16): the first S
# seconds (default 20) of data/logs/dyno_seed1.log.gz at their own pace with BMS_BattCurrent
# (0x0CFF10F3) cut from STOP seconds on (default 10), 300 ms of TractionInverter_Current dropped
# at STOP/2 and every other AuxInverter_Current from 2 s to STOP - 2 s (dropped frames: 20 ms
# gaps, never stale), into busrange-ecu --can vcan0, the bus
# recorded by candump -L. Checked on the host against the recorded input (check_sender_stops.py),
# so that a stall of the player or the ECU under load does not break it:
#  - every Est_Status sent 4 cycle times (40 ms) and the longest tick's run time (busrange-ecu's
#    max_tick_us: a frame goes out when its tick ends) after the last BMS_BattCurrent frame
#    flags the battery current stale (StaleSignalMask bit 0) and a CurrentSource other than 0;
#  - likewise for the other 10 ms inputs: an Est_Status whose tick can have come 40 ms after the
#    input's last frame flags it (the dropped TractionInverter_Current in at least one);
#  - no Est_Status flags a 10 ms input stale unless its sender was really silent for more than 3
#    cycle times within that Est_Status's window (since the previous one): the halved
#    AuxInverter_Current never, nothing else after the stop.
#
#   ecu_sender_stops_vcan.sh --ecu BUSRANGE_ECU --workdir DIR [--seconds S] [--stop S] [--timeout S] [--share DIR]...
# Exit 0 pass, 1 fail, 77 the VM could not boot.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../../.." && pwd)

if [ "${1:-}" = "--inside" ]; then
  set +e
  ecu=$2 work=$3
  cd /tmp
  candump -L vcan0 > /tmp/bus.log 2> /tmp/candump.err &
  dump=$!
  sleep 0.3
  "$ecu" --can vcan0 --json > /tmp/ecu.json 2> /tmp/ecu.err &
  pid=$!
  sleep 1
  canplayer -I "$work/excerpt.log" vcan0=can0
  play_rc=$?
  sleep 0.3
  kill -TERM "$pid"
  wait "$pid"
  ecu_rc=$?
  sleep 0.2
  kill -INT "$dump"
  wait "$dump" || true
  echo "play_rc=$play_rc ecu_rc=$ecu_rc" > "$work/inside.txt"
  cp /tmp/bus.log /tmp/ecu.json /tmp/ecu.err "$work/"
  [ "$play_rc" = 0 ] && [ "$ecu_rc" = 0 ]
  exit $?
fi

ecu="" workdir="" seconds=20 stop=10 timeout_s=150 shares=()
while [ $# -gt 0 ]; do
  case "$1" in
    --ecu) ecu="$2"; shift 2 ;;
    --workdir) workdir="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --stop) stop="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --share) shares+=(--share "$2"); shift 2 ;;
    *) echo "ecu_sender_stops_vcan: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -x "$ecu" ] && [ -n "$workdir" ] || { echo "usage: ecu_sender_stops_vcan.sh --ecu BUSRANGE_ECU --workdir DIR [--seconds S] [--stop S]" >&2; exit 2; }
ecu=$(cd "$(dirname "$ecu")" && pwd)/$(basename "$ecu")
mkdir -p "$workdir/vm"
workdir=$(cd "$workdir/vm" && pwd)
rm -f "$workdir"/{excerpt.log,bus.log,ecu.json,ecu.err,inside.txt}

start=$(date +%s.%N)
{ zcat "$src/data/logs/dyno_seed1.log.gz" || true; } |
  awk -v end="$seconds" -v stop="$stop" '{ t = substr($1, 2, length($1) - 2) - 1700000000; if (t > end) exit
    split($3, p, "#"); if (p[1] == "0CFF10F3" && t >= stop) next
    if (p[1] == "0CFF11EF" && t >= stop / 2 && t < stop / 2 + 0.3) next      # 300 ms of TractionInverter_Current dropped
    if (p[1] == "0CFF12E8" && t >= 2 && t < stop - 2 && ++aux % 2 == 0) next # every other AuxInverter_Current
    print }' > "$workdir/excerpt.log"

set +e
"$src/tests/system/hil/vm/run-in-vm.sh" --workdir "$workdir" --timeout "$timeout_s" \
  --share "$src" "${shares[@]}" -- /bin/bash "$here/ecu_sender_stops_vcan.sh" --inside "$ecu" "$workdir"
rc=$?
set -e
[ "$rc" = 77 ] && exit 77
cat "$workdir/inside.txt" 2>/dev/null || true
[ -s "$workdir/ecu.err" ] && { echo "busrange-ecu stderr:"; cat "$workdir/ecu.err"; }
if [ "$rc" != 0 ]; then
  echo "FAIL: the run in the VM exited $rc (canplayer or busrange-ecu)"
  exit 1
fi
fail=0
max_tick=$(sed -n 's/.*"max_tick_us": \([0-9.]*\).*/\1/p' "$workdir/ecu.json")
echo "busrange-ecu: longest tick ${max_tick:-?} us"
/usr/bin/python3 "$here/check_sender_stops.py" "$workdir/bus.log" "${max_tick:-0}" 0CFF11EF || fail=1
end=$(date +%s.%N)
echo "ecu_sender_stops_vcan: $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s wall, $([ $fail = 0 ] && echo pass || echo FAIL)"
exit $fail
