#!/bin/sh
# Regenerates the bundled virtual-bus demo data in data/logs/ byte for byte:
#   tools/make-demo-logs.sh [BUSRANGE] [--check]
# BUSRANGE is the busrange binary (default: build/host-release/tools/busrange/busrange).
# With --check the files are written to a temporary folder and compared (cmp) with the
# committed ones instead: the ctest vbus_demo_logs runs that.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
busrange=${1:-$root/build/host-release/tools/busrange/busrange}
check=${2:-}
out=$root/data/logs
if [ "$check" = "--check" ]; then
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi
mkdir -p "$out"

# The dyno day: coast-downs, clean synchronous sensors, 1100 s.
"$busrange" vbus dyno --seed 1 --quiet \
  --log "$out/dyno_seed1.log.gz" --truth "$out/dyno_seed1_truth.csv" --truth-every 50 > /dev/null
# A drive: one lap of the CBD cycle and a 60 s layover, DRIVE-like logging.
"$busrange" vbus drive --seed 1 --quiet --cycle "$root/data/cycles/advisor/CYC_CBDBUS.csv" --laps 1 \
  --layover-s 60 --plant "$root/data/plant/mild_summer.toml" \
  --log "$out/drive_cbd_seed1.log.gz" --truth "$out/drive_cbd_seed1_truth.csv" --truth-every 50 > /dev/null

if [ "$check" = "--check" ]; then
  for f in dyno_seed1.log.gz dyno_seed1_truth.csv drive_cbd_seed1.log.gz drive_cbd_seed1_truth.csv; do
    cmp "$out/$f" "$root/data/logs/$f"
  done
  echo "demo logs match"
fi
