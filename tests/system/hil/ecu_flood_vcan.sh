#!/usr/bin/env bash
# The firmware on vcan0 fed as fast as possible (ctest ecu_flood_vcan, label hil; issue 16):
# every frame put on the bus is processed or counted as dropped, by the app (over a tick's
# frame budget, app::kMaxFramesPerTick) or by the kernel (the socket's receive queue full,
# SO_RXQ_OVFL), whatever the load.
#
#   ecu_flood_vcan.sh --ecu BUSRANGE_ECU --workdir DIR [--seconds S] [--timeout S] [--share DIR]...
#
# On the host: the first S seconds (default 60) of data/logs/dyno_seed1.log.gz into
# DIR/excerpt.log; one VM (vm/run-in-vm.sh) runs this script with --inside: busrange-ecu
# --can vcan0 --json, then `canplayer -t` (no timing: as fast as it can write) plays the
# excerpt and, at the same time, 20,000 frames of ids no node sends (an unknown-id flood), then,
# after a second for the app to drain, one marker frame (cansend 7FD#00: an
# id the ECU does not receive) so that the kernel's drop count after the last frame comes
# too (it comes with the next frame delivered), then SIGTERM. Back on the host, from the
# --json: frames_received + kernel_drops (+ the frames the kernel's receive backlog dropped before
# any socket, under load) = the excerpt's frames + the flood's + the marker; the
# unknown ids counted as such (frames_unknown, at most the flood and the marker), no decode
# error; frames the app dropped are flagged (an overrun counted for them); the SoC finite. From the
# Est_* frames recorded (candump -L with a filter on the Est_* ids, so that it drops none):
# every frame whole and every signal finite and in its DBC range (compare_outputs.py
# --frames-only); lost frames (kernel drops and the app's) flagged: FaultFramesLost in an
# Est_Status, and the last Est_Diag's FramesLostCount = kernel_drops + frames_dropped. The
# figures (drops, tick period p50/p99/max) are printed for docs/figures.md.
# Exit 0 pass, 1 fail, 2 bad command line, 77 no VM.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)

# Frames the kernel dropped before any socket saw them (the receive backlog, net.core.
# netdev_max_backlog, full while the sender writes faster than the softirq delivers: under load):
# no socket's SO_RXQ_OVFL counts them, so the app cannot see or flag them. vcan0's rx_dropped
# and the backlog's own count (softnet_stat, column 2, summed over the CPUs) are the same event
# where both count it: the larger.
netdev_drops() {
  local dev backlog=0 d
  dev=$(cat /sys/class/net/vcan0/statistics/rx_dropped 2>/dev/null || echo 0)
  while read -r _ d _; do backlog=$((backlog + 16#$d)); done < /proc/net/softnet_stat
  echo $((dev > backlog ? dev : backlog))
}

if [ "${1:-}" = "--inside" ]; then
  source "$here/hil_lib.sh"
  set +e
  ecu=$2 work=$3
  cd /tmp
  hil_ecu_start "$ecu" 18FF2080:1FFFF0FF  # the Est_* ids only: candump then keeps up
  netdev_before=$(netdev_drops)
  t0=$(date +%s.%N)
  canplayer -t -I "$work/unknown.log" vcan0=can0 2> /tmp/canplayer_unknown.err &
  flood=$!
  canplayer -t -I "$work/excerpt.log" vcan0=can0 2> /tmp/canplayer.err
  play_rc=$?
  wait "$flood"
  flood_rc=$?
  [ "$flood_rc" = 0 ] || play_rc=$flood_rc
  t1=$(date +%s.%N)
  sleep 1
  cansend vcan0 7FD#00
  send_rc=$?
  sleep 1.3  # an Est_Diag (1 s cycle) after the marker's drop count
  hil_ecu_stop
  mv /tmp/bus.log /tmp/est.log
  echo "play_rc=$play_rc send_rc=$send_rc ecu_rc=$ecu_rc play_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')" \
       "netdev_drops=$(($(netdev_drops) - netdev_before))" > "$work/inside.txt"
  cp /tmp/ecu.json /tmp/ecu.err /tmp/est.log /tmp/canplayer.err /tmp/canplayer_unknown.err "$work/"
  [ "$play_rc" = 0 ] && [ "$send_rc" = 0 ] && [ "$ecu_rc" = 0 ]
  exit $?
fi

seconds=60 name=ecu_flood_vcan
# shellcheck source=hil_lib.sh
source "$here/hil_lib.sh"
hil_parse_args "$@"
hil_setup
rm -f "$workdir"/{excerpt.log,unknown.log,ecu.json,ecu.err,est.log,canplayer.err,inside.txt,check.txt}

hil_excerpt "$workdir/excerpt.log"
n_excerpt=$(wc -l < "$workdir/excerpt.log")
# The unknown-id flood, played at the same time: ids no node of the DBC sends (0x7F0-0x7FB).
n_unknown=20000
awk -v n="$n_unknown" 'BEGIN { for (i = 0; i < n; i++) printf "(%d.%06d) can0 7F%X#%016X\n", 1700000000, i, i % 12, i }' \
  > "$workdir/unknown.log"

rc=0
hil_vm -- /bin/bash "$here/ecu_flood_vcan.sh" --inside "$ecu" "$workdir" || rc=$?
[ "$rc" = 77 ] && exit 77
cat "$workdir/inside.txt" 2>/dev/null || true
[ -s "$workdir/canplayer.err" ] && { echo "canplayer stderr:"; cat "$workdir/canplayer.err"; }
[ -s "$workdir/canplayer_unknown.err" ] && { echo "canplayer (flood) stderr:"; cat "$workdir/canplayer_unknown.err"; }
[ -s "$workdir/ecu.err" ] && { echo "busrange-ecu stderr:"; cat "$workdir/ecu.err"; }
[ -f "$workdir/ecu.json" ] && cat "$workdir/ecu.json"
if [ "$rc" != 0 ]; then
  echo "FAIL: the run in the VM exited $rc (canplayer, cansend or busrange-ecu, see above)"
  exit 1
fi

field() { hil_field "$workdir/ecu.json" "$1"; }
received=$(field frames_received) kernel=$(field kernel_drops) app_dropped=$(field frames_dropped)
overruns=$(field overrun_count) soc=$(field soc) unknown=$(field frames_unknown) decode_errors=$(field decode_errors)
expected=$((n_excerpt + n_unknown + 1))
fail=0
echo "frames: $n_excerpt in the excerpt + $n_unknown of unknown ids + 1 marker; received ${received:-?} (of them" \
     "dropped by the app over its budget ${app_dropped:-?}, unknown ids ${unknown:-?}), dropped by the kernel ${kernel:-?}"
if [ -z "$unknown" ] || [ "$unknown" -lt 1 ] || [ "$unknown" -gt $((n_unknown + 1)) ] || [ "${decode_errors:-1}" != 0 ]; then
  echo "FAIL: ${unknown:-?} frames of unknown ids counted (1..$((n_unknown + 1)) expected), ${decode_errors:-?} decode errors"; fail=1
fi
netdev=$(sed -n 's/.*netdev_drops=\([0-9]*\).*/\1/p' "$workdir/inside.txt" 2>/dev/null)
echo "dropped before any socket (the kernel's receive backlog, not visible to the app): ${netdev:-?}"
if [ -z "$received" ] || [ -z "$kernel" ] || [ -z "$netdev" ] || [ $((received + kernel + netdev)) != "$expected" ]; then
  echo "FAIL: received + kernel drops (socket and backlog) = $((${received:-0} + ${kernel:-0} + ${netdev:-0})), not the" \
       "$expected frames put on the bus"; fail=1
fi
if [ "${app_dropped:-0}" != 0 ] && [ "${overruns:-0}" = 0 ]; then
  echo "FAIL: the app dropped $app_dropped frames and flagged no overrun"; fail=1
fi
if ! awk -v s="${soc:-nan}" 'BEGIN { exit !(s + 0 == s && s >= 0 && s <= 1) }'; then
  echo "FAIL: SoC ${soc:-?} not a finite value in 0..1"; fail=1
fi
# The outputs under the flood: whole, finite, in their DBC ranges; the losses flagged and counted.
/usr/bin/python3 "$here/compare_outputs.py" --dbc "$hil_src/dbc/busrange.dbc" --real "$workdir/est.log" --frames-only \
  --lost $(( ${kernel:-0} + ${app_dropped:-0} )) > "$workdir/check.txt" 2>&1 || fail=1
cat "$workdir/check.txt"
echo "tick period: p50 $(field tick_period_p50_us) us, p99 $(field tick_period_p99_us) us, max $(field tick_period_max_us) us; overruns ${overruns:-?}"
echo "$name: $(hil_wall) s wall, $([ $fail = 0 ] && echo pass || echo FAIL)"
exit $fail
