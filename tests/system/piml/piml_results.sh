#!/usr/bin/env bash
# PBM against PIML on held-out data (issue 10, "Results"): the bundled network (training
# seed 1) and the same network trained with seeds 2-5 on the same set, against the fitted
# PBM table, on a dyno day (seed 2) and a New York Bus lap (drive-mode sensors, seed 3) of
# four plants: default, winter, mild summer and full load. None of these logs is in the
# training set (tools/train-regen.sh: seeds 101-103, other cycles, the default plant).
# Usage: piml_results.sh BUILD_DIR WORK_DIR [--json OUT]
set -euo pipefail
build=$1 work=$2
root=$(cd "$(dirname "$0")/../../.." && pwd)
busrange=$build/tools/busrange/busrange
train=$build/tools/train/busrange-train
mkdir -p "$work"

sh "$root/tools/train-regen.sh" "$build" --csv "$work/train.csv"
weights=("$root/data/nn/regen_compact_soc.brnn")
for s in 2 3 4 5; do
  "$train" --data "$work/train.csv" --seed "$s" --quiet --weights "$work/net_seed$s.brnn"
  weights+=("$work/net_seed$s.brnn")
done

runs=()
for plant in default winter mild_summer full_load; do
  opt=()
  [ "$plant" = default ] || opt=(--plant "$root/data/plant/$plant.toml")
  "$busrange" vbus dyno --seed 2 "${opt[@]}" --quiet --log "$work/${plant}_dyno.log.gz" \
    --truth "$work/${plant}_dyno_truth.csv" > /dev/null
  "$busrange" vbus drive --seed 3 "${opt[@]}" --cycle "$root/data/cycles/advisor/CYC_NewYorkBus.csv" --laps 1 \
    --quiet --log "$work/${plant}_nybus.log.gz" --truth "$work/${plant}_nybus_truth.csv" > /dev/null
  runs+=("${plant}_dyno" "${plant}_nybus")
done

for run in "${runs[@]}"; do
  for i in "${!weights[@]}"; do
    "$busrange" evaluate --log "$work/$run.log.gz" --truth "$work/${run}_truth.csv" --weights "${weights[$i]}" \
      --json --quiet > "$work/${run}_seed$((i + 1)).json"
  done
done
python3 "$root/tests/system/piml/piml_table.py" "$work" "${runs[@]}" "${@:3}"
