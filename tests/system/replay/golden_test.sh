#!/usr/bin/env bash
# ctest replay_golden: the demo logs through busrange-ecu, (1) the decoded 1 s outputs
# diffed against tests/system/replay/golden/, (2) the full output logs checked independently
# (check_outputs.py: checksums, alive counters, cycle times, DBC ranges, SoC against the
# truth, net energy against the truth's integral of V*I, distance), (3) the checker
# itself fails on a corrupted log. Regenerate the golden files: tools/update-golden.sh.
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
# Drive mode drops 1-8 s of speed now and then; the distance of a gap is lost (~4 % here).
check --out "$work/drive_cbd_seed1_est.log.gz" --truth "$src/data/logs/drive_cbd_seed1_truth.csv" --soc-pp 1.5 --distance-tol 0.06 || status=1
# The checker must see a flipped bit and a lost frame.
zcat "$work/dyno_seed1_est.log.gz" | awk 'NR == 500 { sub(/#../, "#00") } NR != 900' > "$work/corrupt.log"
if check --out "$work/corrupt.log" --truth "$src/data/logs/dyno_seed1_truth.csv" --soc-pp 1.5 > "$work/corrupt.txt"; then
  echo "FAIL check_outputs.py passed a corrupted log"
  status=1
fi
grep -q checksum "$work/corrupt.txt" && grep -q AliveCounter "$work/corrupt.txt" || { echo "FAIL checker self-test"; cat "$work/corrupt.txt"; status=1; }
exit $status
