#!/usr/bin/env bash
# busrange log from the outside: --help, a gzip round trip, stats --json, exit codes and
# file:line messages for bad input.
set -u
busrange=$1 work=$2
fail() { echo "FAIL: $*"; exit 1; }
cd "$work" || fail "no work folder $work"

for sub in to-csv from-csv stats synth; do
  "$busrange" log "$sub" --help | grep -q "Usage" || fail "log $sub --help"
done

"$busrange" log synth --frames 3000 -o cli.log.gz || fail "synth"
"$busrange" log to-csv cli.log.gz -o cli.csv || fail "to-csv of a gzip log"
[ "$(wc -l < cli.csv)" -eq 3001 ] || fail "to-csv rows: $(wc -l < cli.csv)"
"$busrange" log from-csv cli.csv -o cli.back.log || fail "from-csv"
zcat cli.log.gz | cmp - cli.back.log || fail "gzip log -> csv -> log differs"
"$busrange" log to-csv cli.back.log --wide | "$busrange" log from-csv - -o cli.wide.log || fail "--wide through pipes"
cmp cli.back.log cli.wide.log || fail "--wide round trip differs"

json=$("$busrange" log stats cli.log.gz --json) || fail "stats --json"
echo "$json" | /usr/bin/python3 -c '
import json, sys
d = json.load(sys.stdin)
assert d["frames"] == 3000 and d["malformed_lines"] == 0, d
m = {x["name"]: x for x in d["messages"]}
assert m["BMS_BattCurrent"]["dbc_rate_hz"] == 100 and abs(m["BMS_BattCurrent"]["rate_hz"] - 100) < 1e-6, m["BMS_BattCurrent"]
assert m["VehicleSpeed"]["interval_max_ms"] == 100, m["VehicleSpeed"]
' || fail "stats JSON: $json"

{ head -3 cli.back.log; echo "garbage"; echo "(1700000009.000000) can0 18FEF100#00"; echo "(1.5) can0 123#00"; } > bad.log
err=$("$busrange" log stats bad.log 2>&1 >/dev/null); code=$?
[ $code -eq 0 ] || fail "stats of a log with malformed lines: exit $code, expected 0"
echo "$err" | grep -q "bad.log:4: " || fail "stats does not report bad.log:4: $err"
echo "$err" | grep -q "bad.log:6: " || fail "stats does not report bad.log:6: $err"
"$busrange" log stats bad.log | grep -q "unknown ids: 1 (1 frames).*malformed lines: 2" || fail "stats counts"
err=$("$busrange" log to-csv bad.log -o bad.csv 2>&1); code=$?
[ $code -eq 3 ] || fail "to-csv of malformed lines: exit $code, expected 3"
echo "$err" | grep -q "bad.log:4: " || fail "to-csv does not name file:line: $err"

printf 'time_s,interface,message,BMS_BattCurrent.BattCurrent_A\n1,can0,BMS_BattCurrent,9999\n' > bad.csv
err=$("$busrange" log from-csv bad.csv -o out.log 2>&1); code=$?
[ $code -eq 3 ] || fail "from-csv of a bad value: exit $code, expected 3"
echo "$err" | grep -q "bad.csv:2: BMS_BattCurrent.BattCurrent_A: 9999 outside the DBC range" || fail "from-csv message: $err"

"$busrange" log stats /nonexistent.log 2>/dev/null; code=$?
[ $code -eq 4 ] || fail "missing log: exit $code, expected 4"
"$busrange" log from-csv cli.csv -o /nonexistent/dir/x.log 2>/dev/null; code=$?
[ $code -eq 4 ] || fail "unwritable output: exit $code, expected 4"
"$busrange" log stats 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "missing argument: exit $code, expected 2"
echo "log_cli: ok"
