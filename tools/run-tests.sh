#!/usr/bin/env bash
# The whole test suite: the ECU cross build of the core, the host build with its tests
# (including hardware-in-the-loop on vcan in a QEMU VM), the tests again under AddressSanitizer +
# UBSan, and the libFuzzer targets for a fixed time each. This is what .ci/run calls.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${BUSRANGE_JOBS:-2}

echo "== ECU core: cross build for Cortex-M4F"
cmake --preset arm-m4f >/dev/null
cmake --build --preset arm-m4f -j "$jobs"

echo "== host release build and tests"
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j "$jobs"
ctest --preset host-release -j "$jobs"

echo "== host tests under AddressSanitizer + UBSan"
cmake --preset host-asan >/dev/null
cmake --build --preset host-asan -j "$jobs"
ctest --preset host-asan -j "$jobs" -LE "hil|accuracy"

echo "== fuzzing (clang libFuzzer, ASan + UBSan): the log line parser and the bus decoder"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs"
ctest --preset fuzz
