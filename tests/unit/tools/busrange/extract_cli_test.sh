#!/usr/bin/env bash
# busrange extract from the outside: the bundled dyno log to a training CSV, --json, the
# summary, and bad input with its exit code and a message that names the file (and line).
set -u
busrange=$1 data=$2 work=$3
fail() { echo "FAIL: $*"; exit 1; }
log=$data/logs/dyno_seed1.log.gz truth=$data/logs/dyno_seed1_truth.csv

"$busrange" extract --help | grep -q -- "--decel-threshold" || fail "--help does not list --decel-threshold"

out=$("$busrange" extract --log "$log" --truth "$truth" -o "$work/extract.csv" --json --quiet) || fail "extract failed"
echo "$out" | /usr/bin/python3 -c '
import csv, json, math, sys
d = json.load(sys.stdin)
t = d["total"]
assert t["speed_samples"] == 11001, t
assert t["kept"] + sum(t["rejected"].values()) == t["speed_samples"], t
assert t["kept"] > 3000, t
assert d["logs"][0]["soc_source"] == "truth", d["logs"][0]
assert list(d["theta_bar"]) == ["torque_Nm", "speed_rad_s", "eta_em", "soc", "battery_temp_C"], d["theta_bar"]
assert d["theta_bar"]["torque_Nm"] < 0 and d["pbm_mean_p_em_W"] < 0 and d["measured_mean_p_em_W"] < 0, d
rows = list(csv.reader(open(sys.argv[1])))
assert rows[0] == ["torque_Nm", "speed_rad_s", "eta_em", "soc", "battery_temp_C", "p_em_W"], rows[0]
assert len(rows) == t["kept"] + 1, len(rows)
for r in rows[1:]:
    v = [float(x) for x in r]
    assert all(math.isfinite(x) for x in v) and v[-1] <= 0, r
mean = sum(float(r[-1]) for r in rows[1:]) / t["kept"]
assert abs(mean / d["measured_mean_p_em_W"] - 1) < 1e-9, (mean, d["measured_mean_p_em_W"])
' "$work/extract.csv" || fail "JSON summary or CSV: $out"

# Without --json: the summary on stdout, progress per log on stderr; the thesis's inputs.
"$busrange" extract --log "$log" --inputs thesis -o "$work/thesis.csv" > "$work/summary.txt" 2> "$work/progress.txt" \
  || fail "extract --inputs thesis failed"
head -1 "$work/thesis.csv" | grep -qx "torque_Nm,speed_rad_s,eta_em,p_em_W" || fail "thesis header: $(head -1 "$work/thesis.csv")"
grep -q "kept (thesis inputs)" "$work/summary.txt" || fail "summary: $(cat "$work/summary.txt")"
grep -q "dyno_seed1.log.gz: 11001 speed samples" "$work/progress.txt" || fail "progress: $(cat "$work/progress.txt")"
grep -q "by Coulomb count" "$work/progress.txt" || fail "no truth: SoC not by Coulomb count: $(cat "$work/progress.txt")"

# Never over an input.
cp "$truth" "$work/truth_copy.csv"
"$busrange" extract --log "$log" --truth "$work/truth_copy.csv" -o "$work/truth_copy.csv" --quiet > /dev/null 2>&1; code=$?
[ $code -eq 4 ] || fail "-o over the truth: exit $code, expected 4"
cmp -s "$truth" "$work/truth_copy.csv" || fail "-o over the truth changed it"

"$busrange" extract --log "$work/none.log" -o "$work/x.csv" 2> "$work/err.txt" > /dev/null; code=$?
[ $code -eq 4 ] || fail "missing log: exit $code, expected 4"
grep -q "none.log" "$work/err.txt" || fail "missing log: message does not name it: $(cat "$work/err.txt")"

head -c 100000 "$log" > "$work/cut.log.gz"
"$busrange" extract --log "$work/cut.log.gz" -o "$work/x.csv" 2> "$work/err.txt" > /dev/null; code=$?
[ $code -eq 4 ] || fail "truncated gzip: exit $code, expected 4"
grep -q "cut.log.gz.*after line" "$work/err.txt" || fail "truncated gzip: $(cat "$work/err.txt")"

printf 'time_s,speed_m_s\n0,0\n' > "$work/bad_truth.csv"
"$busrange" extract --log "$log" --truth "$work/bad_truth.csv" -o "$work/x.csv" 2> "$work/err.txt" > /dev/null; code=$?
[ $code -eq 3 ] || fail "bad truth: exit $code, expected 3"
grep -q "bad_truth.csv:1:" "$work/err.txt" || fail "bad truth: message does not name file:line: $(cat "$work/err.txt")"

{ zcat "$log" | head -2000; echo "not a candump line"; zcat "$log" | sed -n '2001,4000p'; } > "$work/malformed.log"
"$busrange" extract --log "$work/malformed.log" -o "$work/x.csv" --quiet 2> "$work/err.txt" > /dev/null; code=$?
[ $code -eq 3 ] || fail "malformed line: exit $code, expected 3"
grep -q "malformed.log:2001:" "$work/err.txt" || fail "malformed line: not named: $(cat "$work/err.txt")"

"$busrange" extract --log "$log" --log "$log" --truth "$truth" -o "$work/x.csv" 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "one truth for two logs: exit $code, expected 2"
"$busrange" extract --log "$log" --decel-threshold 0.5 -o "$work/x.csv" 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "positive threshold: exit $code, expected 2"
"$busrange" extract --log "$log" --decel-threshold -9 -o "$work/x.csv" --quiet > /dev/null 2>&1; code=$?
[ $code -eq 1 ] || fail "no sample kept: exit $code, expected 1"
echo "extract_cli: ok"
