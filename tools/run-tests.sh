#!/usr/bin/env bash
# The whole test suite: the ECU cross builds of the core (the M4F, and the M3 in fixed point), the
# host build with its tests (including hardware-in-the-loop on vcan in a QEMU VM), the tests again
# under AddressSanitizer + UBSan, and the libFuzzer targets for a fixed time each. This is what
# .ci/run calls.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${BUSRANGE_JOBS:-2}

echo "== ECU core: cross build for Cortex-M4F"
cmake --preset arm-m4f >/dev/null
cmake --build --preset arm-m4f -j "$jobs"
echo "== ECU core in fixed point: cross build for Cortex-M3 (no FPU)"
cmake --preset arm-m3 >/dev/null
cmake --build --preset arm-m3 -j "$jobs"

# After a ctest run: says which of its skips are expected here and why ($1: its output).
explain_skips() {
  local skipped n
  skipped=$(sed -n 's/^[[:space:]]*[0-9]* - \([^ ]*\).* (Skipped)$/\1/p' "$1")
  [ -n "$skipped" ] || return 0
  n=$(grep -c -E '/socketcan$|^SocketCanInterop\.' <<< "$skipped" || true)
  if [ "$n" -gt 0 ]; then
    echo "note: the $n SocketCAN tests above are skipped on purpose: this host's kernel has no CAN"
    if grep -q 'hal_contract_socketcan_vcan .*Passed' "$1"; then
      echo "      (socket(PF_CAN) fails); they ran and passed in a VM instead: hal_contract_socketcan_vcan"
    else
      echo "      (socket(PF_CAN) fails); they run in a VM in the release build (hal_contract_socketcan_vcan, label hil)"
    fi
  fi
  for t in $(grep -E '^(hil_vm_kernel|hal_contract_socketcan_vcan|ecu_replay_vcan|ecu_flood_vcan|ecu_sender_stops_vcan|hil_under_load)$' <<< "$skipped"); do
    echo "note: $t skipped: the VM could not boot or get Debian's kernel (tools/fetch-vm-kernel.sh);"
    echo "      the reason is in its output: ctest --preset host-release -R $t -V"
  done
  for t in $(grep -E '^(real_data_checks|i3_crossval)$' <<< "$skipped"); do
    echo "note: $t skipped: the BMW i3 trips are not at ../shared/data/bmw-i3-real-driving beside the"
    echo "      checkout (docs/real-data.md); they are not in the repository"
  done
  n=$(grep -c -v -E '/socketcan$|^SocketCanInterop\.|^(hil_vm_kernel|hal_contract_socketcan_vcan|ecu_replay_vcan|ecu_flood_vcan|ecu_sender_stops_vcan|hil_under_load|real_data_checks|i3_crossval)$' <<< "$skipped" || true)
  [ "$n" = 0 ] || echo "note: $n other skipped tests: see their output with ctest -V -R NAME"
}

echo "== host release build and tests"
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j "$jobs"
rc=0
ctest --preset host-release -j "$jobs" | tee build/host-release/ctest-output.log || rc=$?
explain_skips build/host-release/ctest-output.log
[ "$rc" = 0 ] || exit "$rc"

echo "== host tests under AddressSanitizer + UBSan"
cmake --preset host-asan >/dev/null
cmake --build --preset host-asan -j "$jobs"
# Not under ASan: the VM, the long accuracy runs, training, the demo (each minutes in a debug
# build, and run in release above), and the soak, whose peak-RSS check measures ASan's own
# allocator (its quarantine grows).
ctest --preset host-asan -j "$jobs" -LE "hil|accuracy|train|demo|soak" | tee build/host-asan/ctest-output.log || rc=$?
explain_skips build/host-asan/ctest-output.log
[ "$rc" = 0 ] || exit "$rc"

echo "== fuzzing (clang libFuzzer, ASan + UBSan): log line, bus decoder, config/vehicle/plant TOML, drive cycle, NV store, route image, replay; DBC generator"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs"
ctest --preset fuzz
