#!/usr/bin/env bash
# Regenerates the golden replay output (tests/system/replay/golden/) after an intended change of
# the estimator or the app; review `git diff tests/system/replay/golden` before committing.
# Usage: tools/update-golden.sh [BUILD_DIR]   (default build/host-release)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/host-release}
cmake --build "$build" --target busrange busrange-ecu -j "${BUSRANGE_JOBS:-2}" > /dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bash tests/system/replay/make_golden.sh "$build/tools/busrange/busrange" "$build/tools/ecu/busrange-ecu" tests/system/replay/golden "$work"
git diff --stat -- tests/system/replay/golden || true
