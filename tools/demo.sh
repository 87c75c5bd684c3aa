#!/usr/bin/env bash
# The main job on bundled data: build (release), simulate the default bus on two bus cycles
# with a 5 kW auxiliary load (traces in build/demo/), then replay the bundled demo logs through
# the firmware with the PBM regen table and the PIML network, scored against their truth.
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
echo "== the firmware on the bundled demo logs: PBM (regen table) against PIML (regen network)"
for log in dyno_seed1 drive_cbd_seed1; do
  build/host-release/tools/busrange/busrange evaluate --quiet --log "data/logs/$log.log.gz" \
    --truth "data/logs/${log}_truth.csv"
  echo
done
