# Shared by the HIL scripts (sourced, not run): the common options, the excerpt of the dyno log,
# one VM boot and the --json fields. The callers set `name` (for messages) before sourcing.
#
#   hil_parse_args "$@"   --ecu, --workdir, --seconds, --timeout, --share, --kernel/--moddir; any
#                         other option goes to the caller's hil_option NAME VALUE (returns 1 if unknown)
#   hil_setup             checks --ecu and --workdir, makes $workdir = DIR/vm (shared read-write)
#   hil_excerpt OUT [AWK] the first $seconds of data/logs/dyno_seed1.log.gz into OUT; AWK, if given,
#                         is an awk program run on it (t: seconds of log time, id: the frame's id)
#   hil_vm -- ARGS...     one VM boot (vm/run-in-vm.sh) running ARGS; returns its exit code
#   hil_field FILE KEY    a number from a busrange-ecu --json summary
# Inside the VM (the scripts' --inside part):
#   hil_ecu_start ECU [FILTER]  candump -L vcan0[,FILTER] into /tmp/bus.log, then busrange-ecu
#                         --can vcan0 --json (/tmp/ecu.json, /tmp/ecu.err), a second to start
#   hil_ecu_stop          SIGTERM to busrange-ecu (it saves and exits: ecu_rc), then stops candump
hil_here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
hil_src=$(cd "$hil_here/../../.." && pwd)
ecu="" workdir="" seconds=${seconds:-30} timeout_s=${timeout_s:-150} shares=() vm_kernel=()

hil_parse_args() {
  while [ $# -gt 0 ]; do
    case "$1" in
      --ecu) ecu="$2"; shift 2 ;;
      --workdir) workdir="$2"; shift 2 ;;
      --seconds) seconds="$2"; shift 2 ;;
      --timeout) timeout_s="$2"; shift 2 ;;
      --share) shares+=(--share "$2"); shift 2 ;;
      --kernel|--moddir) vm_kernel+=("$1" "$2"); shift 2 ;;
      -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
      *)
        if [ $# -ge 2 ] && declare -F hil_option > /dev/null && hil_option "$1" "$2"; then shift 2
        else echo "$name: unknown argument $1 (--help)" >&2; exit 2; fi ;;
    esac
  done
}

hil_setup() {
  [ -x "$ecu" ] && [ -n "$workdir" ] || { echo "$name: --ecu BUSRANGE_ECU and --workdir DIR are needed (--help)" >&2; exit 2; }
  ecu=$(cd "$(dirname "$ecu")" && pwd)/$(basename "$ecu")
  # Everything in DIR/vm: run-in-vm.sh shares that folder read-write at its own path.
  mkdir -p "$workdir/vm"
  workdir=$(cd "$workdir/vm" && pwd)
  hil_start=$(date +%s.%N)
}

hil_excerpt() {  # OUT [AWK]: the dyno log's clock starts at 1700000000.01
  local out=$1 prog=${2:-}
  { zcat "$hil_src/data/logs/dyno_seed1.log.gz" || true; } |  # zcat gets SIGPIPE when awk is done
    awk -v end="$seconds" '{ t = substr($1, 2, length($1) - 2) - 1700000000; if (t > end) exit; print }' > "$out"
  if [ -n "$prog" ]; then
    awk "{ t = substr(\$1, 2, length(\$1) - 2) - 1700000000; split(\$3, p, \"#\"); id = p[1] } $prog" "$out" > "$out.tmp"
    mv "$out.tmp" "$out"
  fi
}

hil_vm() {  # -- ARGS...
  [ "${1:-}" = "--" ] && shift
  set +e
  "$hil_src/tests/system/hil/vm/run-in-vm.sh" --workdir "$workdir" --timeout "$timeout_s" \
    "${vm_kernel[@]}" --share "$hil_src" "${shares[@]}" -- "$@"
  local rc=$?
  set -e
  return $rc
}

hil_ecu_start() {
  candump -L "vcan0${2:+,$2}" > /tmp/bus.log 2> /tmp/candump.err &
  hil_dump=$!
  sleep 0.3
  "$1" --can vcan0 --json > /tmp/ecu.json 2> /tmp/ecu.err &
  hil_ecu=$!
  sleep 1
}

hil_ecu_stop() {
  kill -TERM "$hil_ecu"
  wait "$hil_ecu"
  ecu_rc=$?
  sleep 0.2  # the last frames reach candump
  kill -INT "$hil_dump"
  wait "$hil_dump"
}

hil_field() { sed -n "s/.*\"$2\": \([-0-9.a-z]*\).*/\1/p" "$1" | head -1; }

hil_wall() { awk -v a="$hil_start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
