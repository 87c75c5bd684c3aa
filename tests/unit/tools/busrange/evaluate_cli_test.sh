#!/usr/bin/env bash
# busrange evaluate: PBM against PIML on the bundled logs, its JSON, its errors.
# Usage: evaluate_cli_test.sh BUSRANGE DATA_DIR WORK_DIR
set -u
busrange=$1 data=$2 work=$3
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

out=$("$busrange" evaluate --log "$data/logs/dyno_seed1.log.gz" --truth "$data/logs/dyno_seed1_truth.csv" --json --quiet) \
  || fail "evaluate exited $?"
echo "$out" | python3 -c '
import json, math, sys
d = json.load(sys.stdin)
row = d["logs"][0]
for model in ("pbm", "piml"):
    m = row[model]
    assert m["soc_from_truth"] is True, model
    for key in ("terminal_soc_error_pp", "regenerated_error_pct", "consumed_error_pct"):
        assert math.isfinite(m[key]), (model, key)
    assert m["negative_current_error"]["ticks"] > 1000, model
# The network is the bundled one and it is run: PIML and PBM differ.
assert row["pbm"]["negative_current_error"]["mean_A"] != row["piml"]["negative_current_error"]["mean_A"]
assert "bundled" in d["weights"], d["weights"]
' || fail "JSON: $out"
# No null or NaN anywhere: an absent metric is left out, with its reason under n_a.
echo "$out" | grep -q -E 'null|nan|NaN' && fail "null or NaN in the JSON"

# Without a truth the SoC reference is the Coulomb count of the measured current.
"$busrange" evaluate --log "$data/logs/dyno_seed1.log.gz" --json --quiet | grep -q '"soc_from_truth":false' \
  || fail "no truth: not the Coulomb reference"

# Errors: a missing log (4), another log's truth (3), truths that do not pair with the logs (2).
"$busrange" evaluate --log "$work/none.log" --quiet 2>/dev/null; code=$?
[ $code -eq 4 ] || fail "missing log: exit $code, expected 4"
err=$("$busrange" evaluate --log "$data/logs/dyno_seed1.log.gz" --truth "$data/logs/drive_cbd_seed1_truth.csv" --quiet 2>&1 >/dev/null); code=$?
[ $code -eq 3 ] || fail "another log's truth: exit $code, expected 3"
echo "$err" | grep -q "not this log's truth\|not the truth of this log" || fail "another log's truth: message: $err"
"$busrange" evaluate --log "$data/logs/dyno_seed1.log.gz" --truth "$data/logs/dyno_seed1_truth.csv" \
  --truth "$data/logs/dyno_seed1_truth.csv" --quiet 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "two truths for one log: exit $code, expected 2"
# A log with a malformed line or no frame at all is malformed input (3), never scored as n/a.
printf 'garbage\n' > "$work/garbage.log"
"$busrange" evaluate --log "$work/garbage.log" --quiet > /dev/null 2>&1; code=$?
[ $code -eq 3 ] || fail "garbage log: exit $code, expected 3"
: > "$work/empty.log"
err=$("$busrange" evaluate --log "$work/empty.log" --quiet 2>&1 >/dev/null); code=$?
[ $code -eq 3 ] || fail "empty log: exit $code, expected 3"
echo "$err" | grep -q "no CAN frames" || fail "empty log: message: $err"
# A truncated gzip ends the replay with an I/O error (4) under a time limit: it never hangs.
head -c 20000 "$data/logs/dyno_seed1.log.gz" > "$work/truncated.log.gz"
timeout 60 "$busrange" evaluate --log "$work/truncated.log.gz" --quiet > /dev/null 2>&1; code=$?
[ $code -eq 4 ] || fail "truncated gzip: exit $code, expected 4 (124: it hung)"
# A gap of 1e9 s in the log is jumped, not ticked through (it would be 1e11 ticks).
zcat "$data/logs/dyno_seed1.log.gz" | head -2000 > "$work/gap.log"
zcat "$data/logs/dyno_seed1.log.gz" | sed -n 2001,4000p | sed 's/^(17/(27/' >> "$work/gap.log"
timeout 60 "$busrange" evaluate --log "$work/gap.log" --quiet > /dev/null 2>&1; code=$?
[ $code -eq 0 ] || fail "a log with a 1e9 s gap: exit $code, expected 0 (124: it ticked through the gap)"

# A folder: its logs in name order, each with the NAME_truth.csv beside it, and the spread.
rm -rf "$work/folder" && mkdir -p "$work/folder"
for n in dyno_seed1 drive_cbd_seed1; do
  ln -s "$data/logs/$n.log.gz" "$work/folder/$n.log.gz"
  ln -s "$data/logs/${n}_truth.csv" "$work/folder/${n}_truth.csv"
done
"$busrange" route --cycle "$data/cycles/advisor/CYC_CBDBUS.csv" -o "$work/cbd_route.csv" || fail "route exited $?"
"$busrange" evaluate --log "$work/folder" --route "$work/cbd_route.csv" --json --quiet > "$work/folder.json" \
  || fail "evaluate of a folder exited $?"
grep -q -E 'null|nan|NaN' "$work/folder.json" && fail "null or NaN in the folder JSON"
python3 - "$work/folder.json" <<'PY' || fail "folder JSON: $(cat "$work/folder.json")"
import json, statistics, sys
d = json.load(open(sys.argv[1]))
rows = d["logs"]
assert [r["log"].rsplit("/", 1)[1] for r in rows] == ["drive_cbd_seed1.log.gz", "dyno_seed1.log.gz"], rows
assert all(r["truth"].endswith("_truth.csv") and r["pbm"]["soc_from_truth"] for r in rows)
# The spread is over the rows: recompute it.
for model in ("pbm", "piml"):
    v = sorted(r[model]["terminal_soc_error_pp"] for r in rows)
    s = d["over_logs"][model + ".terminal_soc_error_pp"]
    assert s["logs"] == 2 and abs(s["median"] - statistics.median(v)) < 1e-6 and s["max"] == v[-1], (s, v)
    assert abs(s["p90_abs"] - (abs(v[0]) + 0.9 * (abs(v[1]) - abs(v[0])) if abs(v[0]) < abs(v[1]) else abs(v[1]) + 0.9 * (abs(v[0]) - abs(v[1])))) < 1e-6, s
# The CBD lap runs its whole route: the route-end SoC is scored; the dyno day has no route.
drive, dyno = rows
for model in ("pbm", "piml"):
    r = drive[model]["route_end_soc"]
    assert r["points"] > 100 and 0 <= r["max_abs_error_pp"] < 5 and abs(r["route_km"] - 3.2) < 0.3, r
    assert "no route" in dyno[model]["route_end_soc"]["n_a"]["max_abs_error_pp"], dyno[model]["route_end_soc"]
    # Neither is a range run: no range error, with the reason.
    assert "not a range run" in drive[model]["range"]["n_a"]["max_abs_error_pct"], drive[model]["range"]
PY
# Without the route profile the estimator predicts no route end: n/a, with the reason.
"$busrange" evaluate --log "$data/logs/drive_cbd_seed1.log.gz" --truth "$data/logs/drive_cbd_seed1_truth.csv" \
  --json --quiet | grep -q 'give the route profile' || fail "no --route: the route-end SoC is not n/a"
# A folder and --truth do not mix (2); an empty folder is not found (4); a bad route file is bad input (3).
"$busrange" evaluate --log "$work/folder" --truth "$data/logs/dyno_seed1_truth.csv" --quiet 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "folder with --truth: exit $code, expected 2"
mkdir -p "$work/empty_folder"
"$busrange" evaluate --log "$work/empty_folder" --quiet 2>/dev/null; code=$?
[ $code -eq 4 ] || fail "empty folder: exit $code, expected 4"
printf 'distance_m,speed_m_s,grade\n0,5,0\n100,x,0\n' > "$work/bad_route.csv"
err=$("$busrange" evaluate --log "$data/logs/dyno_seed1.log.gz" --route "$work/bad_route.csv" --quiet 2>&1); code=$?
[ $code -eq 3 ] || fail "bad route: exit $code, expected 3"
echo "$err" | grep -q "bad_route.csv:3:" || fail "bad route: message: $err"

# A range run's truth has the true remaining range: the range prediction is scored.
"$busrange" vbus range --seed 3 --initial-soc 0.2 --cycle "$data/cycles/advisor/CYC_MANHATTAN.csv" --mode drive \
  --log "$work/range.log.gz" --truth "$work/range_truth.csv" --truth-every 10 --quiet > /dev/null || fail "vbus range"
"$busrange" evaluate --log "$work/range.log.gz" --truth "$work/range_truth.csv" --json --quiet > "$work/range.json" \
  || fail "evaluate of a range run exited $?"
python3 - "$work/range.json" "$work/range_truth.csv" <<'PY' || fail "range JSON: $(cat "$work/range.json")"
import csv, json, sys
d = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
total = float(next(r["true_remaining_range_km"] for r in rows if r["true_remaining_range_km"]))
for model in ("pbm", "piml"):
    r = d["logs"][0][model]["range"]
    assert abs(r["true_total_km"] - total) < 0.05, (r, total)
    assert r["points"] > 1000 and 0 < r["max_abs_error_pct"] < 50 and 0 <= r["band_coverage_pct"] <= 100, r
PY
echo "evaluate_cli: ok"
