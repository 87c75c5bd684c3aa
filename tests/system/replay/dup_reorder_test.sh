#!/usr/bin/env bash
# Duplicated and reordered frames (issue 16): the inputs carry no alive counter, so the
# firmware cannot tell; its outputs must stay within a stated tolerance of the clean run and
# no fault may be raised. Virtual time (busrange-ecu --replay), deterministic: the first 300 s
# of data/logs/dyno_seed1.log.gz as they are; with every 10th frame sent twice (same time);
# with every 7th frame and the next swapped (times kept, as on a bus where two nodes' frames
# race; not in the first 7 frames: before the first BMS_BattCurrent a swap shows a current
# fallback, rightly). Tolerances (against the clean run's --json): SoC 0.1 pp, consumed
# energy and distance 1 % (+ 0.01), range 2 %; the fault bits and every fault counter the same.
#
#   dup_reorder_test.sh BUSRANGE_ECU WORKDIR    (exit 0 pass, 1 fail)
set -euo pipefail
ecu=$1 work=$2
src=$(cd "$(dirname "$0")/../../.." && pwd)
mkdir -p "$work"
{ zcat "$src/data/logs/dyno_seed1.log.gz" || true; } |
  awk '{ t = substr($1, 2, length($1) - 2) - 1700000000; if (t > 300) exit; print }' > "$work/clean.log"
awk '{ print; if (NR % 10 == 0) print }' "$work/clean.log" > "$work/dup.log"
awk '{ l[NR] = $0 } END { for (i = 1; i <= NR; i++) {
       if (i > 7 && i % 7 == 1 && i < NR) { split(l[i], a, " "); split(l[i + 1], b, " ")
         print a[1], a[2], b[3]; print b[1], b[2], a[3]; i++ } else print l[i] } }' "$work/clean.log" > "$work/reorder.log"
for run in clean dup reorder; do
  "$ecu" --replay "$work/$run.log" --json > "$work/$run.json"
done
/usr/bin/python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
runs = {r: json.load(open("%s/%s.json" % (work, r))) for r in ("clean", "dup", "reorder")}
clean = runs["clean"]
same = ["faults", "stale_count", "range_count", "jump_count", "time_backwards_count", "time_gap_count",
        "overrun_count", "fallback_count", "frames_dropped", "decode_errors"]
fail = []
for name in ("dup", "reorder"):
    r = runs[name]
    print("%s: %d frames (clean %d); SoC %.6f (clean %.6f), consumed %.3f kWh (%.3f), distance %.3f km (%.3f), "
          "range %.2f km (%.2f); faults %d, stale %d, jump %d, fallback %d" % (
              name, r["frames_received"], clean["frames_received"], r["soc"], clean["soc"], r["consumed_kWh"],
              clean["consumed_kWh"], r["distance_km"], clean["distance_km"], r["range_km"], clean["range_km"],
              r["faults"], r["stale_count"], r["jump_count"], r["fallback_count"]))
    if abs(r["soc"] - clean["soc"]) > 0.001:
        fail.append("%s: SoC off by %.3f pp" % (name, 100 * abs(r["soc"] - clean["soc"])))
    for k in ("consumed_kWh", "distance_km"):
        if abs(r[k] - clean[k]) > 0.01 * abs(clean[k]) + 0.01:
            fail.append("%s: %s %.3f against %.3f" % (name, k, r[k], clean[k]))
    if abs(r["range_km"] - clean["range_km"]) > 0.02 * clean["range_km"]:
        fail.append("%s: range %.2f km against %.2f" % (name, r["range_km"], clean["range_km"]))
    for k in same:
        if r[k] != clean[k]:
            fail.append("%s: %s %s, clean %s" % (name, k, r[k], clean[k]))
if runs["dup"]["frames_received"] <= clean["frames_received"]:
    fail.append("dup: no frame duplicated")
for m in fail:
    print("FAIL " + m)
sys.exit(1 if fail else 0)
PY
