#!/usr/bin/env bash
# Replays the bundled demo logs through busrange-ecu and writes the golden output:
# for each log, the Est_* signals decoded by `busrange log to-csv --wide`, one row per
# second (the row of Est_Diag, the last frame of the 1 s tick, carries every output
# forward-filled), without AliveCounter and Checksum (checked on the full log instead).
# Usage: make_golden.sh BUSRANGE BUSRANGE_ECU OUT_DIR WORK_DIR
# WORK_DIR keeps the full output logs (NAME_est.log.gz) for check_outputs.py.
set -euo pipefail
busrange=$1 ecu=$2 out=$3 work=$4
src=$(cd "$(dirname "$0")/../../.." && pwd)
mkdir -p "$out" "$work"
for name in dyno_seed1 drive_cbd_seed1; do
  "$ecu" --replay "$src/data/logs/$name.log.gz" --out "$work/${name}_est.log.gz" > /dev/null
  "$busrange" log to-csv "$work/${name}_est.log.gz" --wide -o "$work/${name}_est.csv"
  awk -F, -v OFS=, '
    NR == 1 {
      n = 0
      for (i = 4; i <= NF; ++i)
        if ($i ~ /^Est_/ && $i !~ /\.(AliveCounter|Checksum)$/) keep[++n] = i
      line = "time_s"
      for (k = 1; k <= n; ++k) line = line OFS $(keep[k])
      print line
      next
    }
    $3 == "Est_Diag" {
      line = $1
      for (k = 1; k <= n; ++k) line = line OFS $(keep[k])
      print line
    }' "$work/${name}_est.csv" > "$out/${name}_est_1s.csv"
done
