#!/usr/bin/env bash
# The main job on bundled data: build (release) and simulate the default bus on the
# Manhattan bus cycle with a 5 kW auxiliary load; the trace goes to build/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${BUSRANGE_JOBS:-2}
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j "$jobs" --target busrange
mkdir -p build/demo
for cycle in CYC_MANHATTAN CYC_OCC; do
  build/host-release/tools/busrange/busrange simulate --cycle "data/cycles/advisor/$cycle.csv" --aux-kw 5 \
    --trace "build/demo/${cycle}_trace.csv"
  echo
done
