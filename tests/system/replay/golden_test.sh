#!/usr/bin/env bash
# ctest replay_golden: the demo logs through busrange-ecu, (1) the decoded 1 s outputs
# diffed against tests/system/replay/golden/, (2) the full output logs checked independently
# (check_outputs.py: checksums, alive counters, cycle times, DBC ranges, SoC against the
# truth, net energy against the truth's integral of V*I, distance, consumption, and the range
# against a recomputation from the truth), (3) the checker itself fails on a corrupted log,
# on a tripled range and on a consumption 10 % off (frames re-packed with a valid CRC).
# Regenerate the golden files: tools/update-golden.sh.
# Usage: golden_test.sh BUSRANGE BUSRANGE_ECU PYTHON WORK_DIR
set -uo pipefail
busrange=$1 ecu=$2 python=$3 work=$4
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../../.." && pwd)
rm -rf "$work" && mkdir -p "$work"
status=0
bash "$here/make_golden.sh" "$busrange" "$ecu" "$work/golden" "$work" || exit 1
for f in "$here"/golden/*.csv; do
  if ! diff -u "$f" "$work/golden/$(basename "$f")" > "$work/$(basename "$f").diff"; then
    echo "FAIL golden: $(basename "$f") differs (first lines below; all in $work/$(basename "$f").diff)."
    echo "     If the change is intended: tools/update-golden.sh, review the diff, commit it."
    head -20 "$work/$(basename "$f").diff"
    status=1
  fi
done
[ "$(ls "$here"/golden/*.csv | wc -l)" = "$(ls "$work"/golden/*.csv | wc -l)" ] || { echo "FAIL golden: file set"; status=1; }
check() { "$python" "$here/check_outputs.py" --dbc "$src/dbc/busrange.dbc" "$@" 2> >(grep -v 'is not supported' >&2); }
check --out "$work/dyno_seed1_est.log.gz" --truth "$src/data/logs/dyno_seed1_truth.csv" --soc-pp 1.5 --clean || status=1
# Drive mode drops 1-8 s of speed now and then: bridged at the last speed (speed.bridge_max_s),
# so the distance holds the default 2 % (+1 % is the speed sensor's gain).
check --out "$work/drive_cbd_seed1_est.log.gz" --truth "$src/data/logs/drive_cbd_seed1_truth.csv" --soc-pp 1.5 || status=1
# The checker must see a flipped bit and a lost frame.
zcat "$work/dyno_seed1_est.log.gz" | awk 'NR == 500 { sub(/#../, "#00") } NR != 900' > "$work/corrupt.log"
if check --out "$work/corrupt.log" --truth "$src/data/logs/dyno_seed1_truth.csv" --soc-pp 1.5 > "$work/corrupt.txt"; then
  echo "FAIL check_outputs.py passed a corrupted log"
  status=1
fi
grep -q checksum "$work/corrupt.txt" && grep -q AliveCounter "$work/corrupt.txt" || { echo "FAIL checker self-test"; cat "$work/corrupt.txt"; status=1; }
# ... and a range tripled, a consumption 10 % high, with checksums that are right.
scale() { "$python" "$here/scale_outputs.py" "$src/dbc/busrange.dbc" "$work/dyno_seed1_est.log.gz" "$@" 2> >(grep -v 'is not supported' >&2); }
scale "$work/range_x3.log" Est_Range RangeRemaining_km,RangeLow_km,RangeHigh_km 3
if check --out "$work/range_x3.log" --truth "$src/data/logs/dyno_seed1_truth.csv" --soc-pp 1.5 > "$work/range_x3.txt"; then
  echo "FAIL check_outputs.py passed a tripled range"
  status=1
fi
grep -q "FAIL.*RangeRemaining_km" "$work/range_x3.txt" && ! grep -q checksum "$work/range_x3.txt" || { echo "FAIL range self-test"; head "$work/range_x3.txt"; status=1; }
scale "$work/consumption_x1.1.log" Est_Consumption ConsumptionTrip_kWhPerKm,ConsumptionRolling_kWhPerKm 1.1
if check --out "$work/consumption_x1.1.log" --truth "$src/data/logs/dyno_seed1_truth.csv" --soc-pp 1.5 > "$work/consumption.txt"; then
  echo "FAIL check_outputs.py passed a consumption 10 % off"
  status=1
fi
exit $status
