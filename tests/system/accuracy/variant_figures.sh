#!/usr/bin/env bash
# Issue 9's plant variants (tests/fixtures/plant/) on CYC_OCC range runs, seeds 1, 2 and 7,
# the estimator built from the nominal vehicle file and a configuration file (default:
# data/config/estimator_default.toml; tests/fixtures/config/before_issue9.toml gives the
# settings before issue 9, which were the plant's own). One JSON line per run on stdout
# (accuracy_report --json); the table of docs/firmware.md is made from them by
# variant_table.py. About 25 runs of 5-15 s each: run by hand, not in CI.
# Usage: variant_figures.sh BUILD_DIR [CONFIG_FILE] [SEED...]
set -euo pipefail
build=$1
config=${2:-estimator_default.toml}
shift $(( $# > 1 ? 2 : 1 ))
seeds=${*:-1 2 7}
here=$(cd "$(dirname "$0")" && pwd)
fixtures=$(cd "$here/../../fixtures/plant" && pwd)
report=$build/tests/system/accuracy/accuracy_report
jobs=${BUSRANGE_JOBS:-2}
{
  for seed in $seeds; do
    for plant in pack_92pct pack_85pct_r150 hot_day winter_heater_4kw winter_heater_3_8 winter_heat_capacity_1_8 \
                 heavy_bus bms_taper_80; do
      echo "--plant $fixtures/$plant.toml --seed $seed --name ${plant}_seed$seed"
    done
    echo "--plant default --seed $seed --cycle CYC_OCC --then-cycle CYC_NewYorkBus --then-after-laps 4 --name route_change_seed$seed"
  done
} | xargs -P "$jobs" -L 1 "$report" --json --config "$config"
