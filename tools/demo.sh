#!/usr/bin/env bash
# The main job on bundled data: build (release), then `busrange demo`: the virtual bus writes
# dyno and drive logs, the regen network is trained on them, the firmware replays held-out logs
# with the PBM table and the new PIML network and a range run is streamed into it, the thesis's
# metrics are printed (as Tables 5 and 6, and the range) and a report is written with gnuplot
# figures: build/busrange-demo/report/index.html (docs/report.md).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${BUSRANGE_JOBS:-2}
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j "$jobs" --target busrange
exec build/host-release/tools/busrange/busrange demo --out build/busrange-demo "$@"
