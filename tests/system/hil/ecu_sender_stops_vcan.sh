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
# Exit 0 pass, 1 fail, 2 bad command line, 77 the VM could not boot.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
if [ "${1:-}" = "--inside" ]; then
  source "$here/hil_lib.sh"
  set +e
  ecu=$2 work=$3
  cd /tmp
  hil_ecu_start "$ecu"
  canplayer -I "$work/excerpt.log" vcan0=can0
  play_rc=$?
  sleep 0.3
  hil_ecu_stop
  echo "play_rc=$play_rc ecu_rc=$ecu_rc" > "$work/inside.txt"
  cp /tmp/bus.log /tmp/ecu.json /tmp/ecu.err "$work/"
  [ "$play_rc" = 0 ] && [ "$ecu_rc" = 0 ]
  exit $?
fi

seconds=20 stop=10 name=ecu_sender_stops_vcan
hil_option() { case "$1" in --stop) stop=$2 ;; *) return 1 ;; esac; }
# shellcheck source=hil_lib.sh
source "$here/hil_lib.sh"
hil_parse_args "$@"
hil_setup
rm -f "$workdir"/{excerpt.log,bus.log,ecu.json,ecu.err,inside.txt}

hil_excerpt "$workdir/excerpt.log" "
  id == \"0CFF10F3\" && t >= $stop { next }
  id == \"0CFF11EF\" && t >= $stop / 2 && t < $stop / 2 + 0.3 { next }      # 300 ms of TractionInverter_Current dropped
  id == \"0CFF12E8\" && t >= 2 && t < $stop - 2 && ++aux % 2 == 0 { next } # every other AuxInverter_Current
  { print }"

rc=0
hil_vm -- /bin/bash "$here/ecu_sender_stops_vcan.sh" --inside "$ecu" "$workdir" || rc=$?
[ "$rc" = 77 ] && exit 77
cat "$workdir/inside.txt" 2>/dev/null || true
[ -s "$workdir/ecu.err" ] && { echo "busrange-ecu stderr:"; cat "$workdir/ecu.err"; }
if [ "$rc" != 0 ]; then
  echo "FAIL: the run in the VM exited $rc (canplayer or busrange-ecu)"
  exit 1
fi
fail=0
max_tick=$(hil_field "$workdir/ecu.json" max_tick_us)
j=$workdir/ecu.json
echo "busrange-ecu: longest tick ${max_tick:-?} us; tick period p50 $(hil_field "$j" tick_period_p50_us) us," \
     "p99 $(hil_field "$j" tick_period_p99_us) us, max $(hil_field "$j" tick_period_max_us) us;" \
     "longest frame wait $(hil_field "$j" max_frame_age_us) us"
/usr/bin/python3 "$here/check_sender_stops.py" "$workdir/bus.log" "${max_tick:-0}" 0CFF11EF \
  --max-age "$(hil_field "$j" max_frame_age_us)" || fail=1
echo "$name: $(hil_wall) s wall, $([ $fail = 0 ] && echo pass || echo FAIL)"
exit $fail
