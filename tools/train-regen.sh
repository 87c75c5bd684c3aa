#!/bin/sh
# Retrains the bundled bus's regen network and refits its PBM regen table from dyno days of
# the virtual bus's default plant (docs/nn.md, "The bundled network"):
#   tools/train-regen.sh [BUILD] [--check | --csv FILE]
# BUILD is the host build folder (default: build/host-release). It writes
#   data/nn/regen_compact_soc.brnn        the weights file (busrange-ecu/simulate --weights)
#   firmware/nn/weights/regen_compact_soc.hpp  the same as a header (the ECU build)
#   data/nn/training.txt                       what was trained on, the fitted table, the scores
# With --check it writes to a temporary folder and compares (cmp) with the committed files
# instead: the ctest regen_weights_reproduce runs that. The same seeds give the same bits.
# With --csv FILE it only writes the training set there (for training other seeds).
#
# Training data, all of the virtual bus's default plant: dyno days (coast-downs, clean
# sensors) with seeds 101-103 from four initial SoCs (the BMS charge limit falls with SoC),
# and one lap each of four drive cycles with drive-mode sensors (seeds 101-102: harder
# braking than a coast-down, which the network would otherwise have to extrapolate to).
# Every regen tick is kept (a <= -0.01 m/s^2, no run length): the network is applied in every
# regen tick, and the thesis's eq. 20 (-0.2 m/s^2 for 4 samples) left the gentle and short
# decelerations to extrapolation (docs/nn.md measures both). Held out: the bundled demo
# logs (seed 1), other seeds, the CBD and New York Bus cycles, and every other plant.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/host-release}
check=${2:-}
csv_out=${3:-}
if [ "$check" = "--csv" ] && [ -z "$csv_out" ]; then echo "train-regen: --csv needs a file" >&2; exit 2; fi
busrange=$build/tools/busrange/busrange
train=$build/tools/train/busrange-train
for exe in "$busrange" "$train"; do
  [ -x "$exe" ] || { echo "train-regen: $exe not built (cmake --build --preset host-release)" >&2; exit 4; }
done
seed=1  # the training seed of the shipped network

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ "$check" = "--check" ]; then
  out_data=$work/out
  out_header=$work/out
else
  out_data=$root/data/nn
  out_header=$root/firmware/nn/weights
fi
mkdir -p "$out_data" "$out_header"

logs=""
for s in 101 102 103; do
  for soc in 0.95 0.8 0.65 0.5; do
    "$busrange" vbus dyno --seed "$s" --initial-soc "$soc" --quiet \
      --log "$work/dyno_${s}_${soc}.log.gz" --truth "$work/dyno_${s}_${soc}_truth.csv" > /dev/null
    logs="$logs --log $work/dyno_${s}_${soc}.log.gz --truth $work/dyno_${s}_${soc}_truth.csv"
  done
done
for s in 101 102; do
  for cycle in MANHATTAN OCC ARTERIAL UDDSHDV; do
    "$busrange" vbus drive --seed "$s" --cycle "$root/data/cycles/advisor/CYC_$cycle.csv" --laps 1 --quiet \
      --log "$work/drive_${s}_${cycle}.log.gz" --truth "$work/drive_${s}_${cycle}_truth.csv" > /dev/null
    logs="$logs --log $work/drive_${s}_${cycle}.log.gz --truth $work/drive_${s}_${cycle}_truth.csv"
  done
done
# shellcheck disable=SC2086 # $logs is a list of options
"$busrange" extract $logs --inputs soc --decel-threshold -0.01 --decel-count 1 --quiet \
  -o "$work/train_soc.csv" --json > "$work/extract.json"

if [ "$check" = "--csv" ]; then
  cp "$work/train_soc.csv" "$csv_out"
  exit 0
fi

"$train" --data "$work/train_soc.csv" --seed "$seed" --quiet --name regen_compact_soc \
  --header "$out_header/regen_compact_soc.hpp" --weights "$out_data/regen_compact_soc.brnn"
# The table flat below the BMS knee (0.85): below it the pack takes charge freely, and a
# breakpoint at 0 would only fit which SoCs the drives happened to start from.
"$train" --data "$work/train_soc.csv" --fit-regen-table --table-soc 0.85,0.9,0.95,1 \
  --table-prior 0.88,0.8,0.5,0 > "$work/table.txt"

{
  echo "# The bundled regen network and PBM table: tools/train-regen.sh (do not edit)."
  echo "# Training set, default plant: busrange vbus dyno, seeds 101-103, initial SoC 0.95/0.8/0.65/0.5;"
  echo "# busrange vbus drive, seeds 101-102, one lap of CYC_MANHATTAN, CYC_OCC, CYC_ARTERIAL, CYC_UDDSHDV;"
  echo "# busrange extract --inputs soc --decel-threshold -0.01 --decel-count 1;"
  echo "# busrange-train --seed $seed (the compact preset)."
  python3 -c 'import json, sys; t = json.load(open(sys.argv[1]))["total"]; print("# speed samples %d, kept %d" % (t["speed_samples"], t["kept"]))' \
    "$work/extract.json"
  cat "$work/table.txt"
} > "$out_data/training.txt"

if [ "$check" = "--check" ]; then
  cmp "$out_data/regen_compact_soc.brnn" "$root/data/nn/regen_compact_soc.brnn"
  cmp "$out_header/regen_compact_soc.hpp" "$root/firmware/nn/weights/regen_compact_soc.hpp"
  cmp "$out_data/training.txt" "$root/data/nn/training.txt"
  echo "regen weights reproduce bit for bit"
fi
