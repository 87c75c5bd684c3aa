#!/usr/bin/env bash
# Hardware-in-the-loop replay of the firmware through a real SocketCAN interface, real time against
# virtual time (ctest ecu_replay_vcan, label hil; issue 16; docs/hal.md "HIL replay of the firmware").
#
#   ecu_replay_vcan.sh --ecu BUSRANGE_ECU --workdir DIR [--seconds S] [--scenarios LIST] [--timeout S]
#                      [--share DIR]... [--kernel VMLINUZ [--moddir DIR]]
#
# LIST (default clean,dup,reorder), each a run of the first S seconds (default 30) of
# data/logs/dyno_seed1.log.gz, all in one VM boot (tests/system/hil/vm/run-in-vm.sh):
#   clean    the excerpt as it is
#   dup      every 10th frame sent twice (the inputs carry no alive counter: nobody can tell)
#   reorder  every 7th frame swapped with the next, times kept (two nodes' frames racing)
# Inside, per scenario: candump -L vcan0 records the bus, busrange-ecu --can vcan0 --json starts,
# 1 s later canplayer -I plays the scenario's excerpt at its own pace, then SIGTERM. Back on the
# host, per scenario, only what load cannot break is asserted:
#   - canplayer and busrange-ecu exit 0; every frame played was received or counted as a kernel
#     drop (frames_received + kernel_drops), no send error;
#   - tests/system/hil/compare_outputs.py: the Est_* frames against busrange-ecu --replay of the
#     clean excerpt in virtual time, ticking at the real run's phase (a marker frame at its first
#     tick): the frames whole (checksum, alive counter, DBC ranges), the same messages in the same
#     order, counts within +-1, each value within max|d/dt| x the measured timing offset + 1 LSB;
#   - check_sender_stops.py --no-stop: no fault the recorded input does not justify (a stale flag
#     only after a real silence of the sender, e.g. canplayer stalled by load).
# The timing (tick period p50/p99/max, timing offset, each message's period) is printed for
# docs/figures.md, not asserted. Exit 0 pass, 1 fail, 2 bad command line, 77 the VM could not boot.
set -euo pipefail
name=ecu_replay_vcan

here=$(cd "$(dirname "$0")" && pwd)
if [ "${1:-}" = "--inside" ]; then
  # Inside the VM: $2 the ECU binary, $3 the work folder (read-write share), then the scenarios.
  source "$here/hil_lib.sh"
  set +e
  ecu=$2 work=$3
  shift 3
  cd /tmp
  all=0
  for s in "$@"; do
    hil_ecu_start "$ecu"
    t0=$(date +%s.%N)
    canplayer -I "$work/excerpt_$s.log" vcan0=can0
    play_rc=$?
    t1=$(date +%s.%N)
    sleep 0.3
    hil_ecu_stop
    echo "$s: play_rc=$play_rc ecu_rc=$ecu_rc play_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')" \
      > "$work/inside_$s.txt"
    cp /tmp/bus.log "$work/bus_$s.log"; cp /tmp/ecu.json "$work/ecu_$s.json"; cp /tmp/ecu.err "$work/ecu_$s.err"
    [ "$play_rc" = 0 ] && [ "$ecu_rc" = 0 ] || all=1
  done
  exit $all
fi

scenarios=clean,dup,reorder
hil_option() { case "$1" in --scenarios) scenarios=$2 ;; *) return 1 ;; esac; }
# shellcheck source=hil_lib.sh
source "$here/hil_lib.sh"
hil_parse_args "$@"
hil_setup
IFS=, read -r -a runs <<< "$scenarios"
rm -f "$workdir"/{excerpt,bus,ecu,inside,ref,virt}_* "$workdir"/check_*.txt

hil_excerpt "$workdir/excerpt_clean.log"
for s in "${runs[@]}"; do
  case "$s" in
    clean) ;;
    dup) awk '{ print; if (NR % 10 == 0) print }' "$workdir/excerpt_clean.log" > "$workdir/excerpt_dup.log" ;;
    # Not in the first 7 frames: before the first BMS_BattCurrent a swap shows a current fallback, rightly.
    reorder) awk '{ l[NR] = $0 } END { for (i = 1; i <= NR; i++) {
               if (i > 7 && i % 7 == 1 && i < NR) { split(l[i], a, " "); split(l[i + 1], b, " ")
                 print a[1], a[2], b[3]; print b[1], b[2], a[3]; i++ } else print l[i] } }' \
               "$workdir/excerpt_clean.log" > "$workdir/excerpt_reorder.log" ;;
    *) echo "$name: unknown scenario $s (clean, dup, reorder)" >&2; exit 2 ;;
  esac
done

rc=0
hil_vm -- /bin/bash "$here/ecu_replay_vcan.sh" --inside "$ecu" "$workdir" "${runs[@]}" || rc=$?
[ "$rc" = 77 ] && exit 77
fail=0
if [ "$rc" != 0 ]; then echo "FAIL: the run in the VM exited $rc (canplayer or busrange-ecu, see below)"; fail=1; fi

for s in "${runs[@]}"; do
  echo "== $s"
  cat "$workdir/inside_$s.txt" 2>/dev/null || { echo "FAIL: $s did not run"; fail=1; continue; }
  [ -s "$workdir/ecu_$s.err" ] && { echo "busrange-ecu stderr:"; cat "$workdir/ecu_$s.err"; }
  json=$workdir/ecu_$s.json
  n_played=$(wc -l < "$workdir/excerpt_$s.log")
  received=$(hil_field "$json" frames_received) kernel=$(hil_field "$json" kernel_drops)
  send_errors=$(hil_field "$json" send_errors) max_tick=$(hil_field "$json" max_tick_us)
  echo "busrange-ecu: ${received:-?} frames received + ${kernel:-?} kernel drops of $n_played played," \
       "${send_errors:-?} send errors; tick period p50 $(hil_field "$json" tick_period_p50_us) us," \
       "p99 $(hil_field "$json" tick_period_p99_us) us, max $(hil_field "$json" tick_period_max_us) us;" \
       "longest tick ${max_tick:-?} us, longest frame wait $(hil_field "$json" max_frame_age_us) us," \
       "overruns $(hil_field "$json" overrun_count) in $(hil_field "$json" wall_s) s"
  if [ -z "$received" ] || [ -z "$kernel" ] || [ $((received + kernel)) != "$n_played" ] || [ "${send_errors:-1}" != 0 ]; then
    echo "FAIL: $s: received + kernel drops is not the $n_played frames played, or send errors"; fail=1
  fi
  bus=$workdir/bus_$s.log
  # The reference: the clean excerpt in virtual time from the real run's first tick (its first
  # Est_* frame) on, a marker frame (an id the ECU does not receive) there; epoch = the first
  # input's receive time minus its log time.
  marker=$(awk 'NR == FNR { if (FNR == 1) first_log = substr($1, 2, length($1) - 2); next }
                { t = substr($1, 2, length($1) - 2); split($3, p, "#") }
                p[1] !~ /^18FF2[0-9A-F]80$/ && epoch == "" { epoch = t - first_log }
                p[1] ~ /^18FF2[0-9A-F]80$/ && est == "" { est = t }
                END { if (epoch != "" && est != "") printf "%.6f", est - epoch }' "$workdir/excerpt_$s.log" "$bus")
  if [ -z "$marker" ]; then echo "FAIL: $s: no input or no Est_* frame recorded"; fail=1; continue; fi
  { echo "($marker) can0 7FD#00"; cat "$workdir/excerpt_clean.log"; } > "$workdir/ref_$s.log"
  "$ecu" --replay "$workdir/ref_$s.log" --out "$workdir/virt_$s.log" > /dev/null
  /usr/bin/python3 "$here/compare_outputs.py" --dbc "$hil_src/dbc/busrange.dbc" --real "$bus" \
    --excerpt "$workdir/excerpt_$s.log" --virtual "$workdir/virt_$s.log" --periods > "$workdir/check_$s.txt" 2>&1 || fail=1
  /usr/bin/python3 "$here/check_sender_stops.py" --no-stop "$bus" "${max_tick:-0}" "${kernel:-0}" \
    --max-age "$(hil_field "$json" max_frame_age_us)" \
    >> "$workdir/check_$s.txt" 2>&1 || fail=1
  cat "$workdir/check_$s.txt"
done
echo "$name: $(hil_wall) s wall, $([ $fail = 0 ] && echo pass || echo FAIL)"
exit $fail
