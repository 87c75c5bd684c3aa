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
echo "evaluate_cli: ok"
