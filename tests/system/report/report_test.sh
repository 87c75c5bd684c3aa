#!/usr/bin/env bash
# busrange demo end to end, and busrange report on the bundled logs: the folders they write are
# checked by check_report.py (figures, data, links, numbers = evaluate --json, PBM = PIML on
# traction); the report's refusals and errors.
# Usage: report_test.sh demo|report BUSRANGE DATA_DIR WORK_DIR
set -u
mode=$1 busrange=$2 data=$3 work=$4
here=$(cd "$(dirname "$0")" && pwd)
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work"

if [ "$mode" = demo ]; then
  start_ms=$(($(date +%s%N) / 1000000))
  "$busrange" demo --out "$work/demo" > "$work/demo.txt" 2> "$work/demo.err" || fail "demo exited $?: $(cat "$work/demo.err")"
  wall_ms=$(($(date +%s%N) / 1000000 - start_ms))
  cat "$work/demo.txt"
  grep -q "^busrange demo \[6/6\]" "$work/demo.err" || fail "no progress line per stage: $(cat "$work/demo.err")"
  grep -q "Table 5" "$work/demo.txt" && grep -q "Table 6" "$work/demo.txt" && grep -q "^Range from SoC" "$work/demo.txt" \
    || fail "the summary lacks Table 5, Table 6 or the range"
  grep -q "$work/demo/report/index.html" "$work/demo.txt" || fail "the summary does not say where the report is"
  grep -q -E 'nan|inf' "$work/demo.txt" && fail "NaN or inf in the summary"
  # The report's numbers are busrange evaluate --json's for the same logs, setup and network.
  logs=$work/demo/logs
  "$busrange" evaluate --quiet --json --log "$logs/dyno_soc65.log.gz" --log "$logs/route_cbd.log.gz" \
    --truth "$logs/dyno_soc65_truth.csv" --truth "$logs/route_cbd_truth.csv" --route "$work/demo/route_cbd.csv" \
    --weights "$work/demo/regen_demo.brnn" > "$work/evaluate.json" || fail "evaluate exited $?"
  python3 "$here/check_report.py" "$work/demo/report" --evaluate-json "$work/evaluate.json" || exit 1
  # A second run into the same folder is allowed (its marker); a foreign folder is refused.
  mkdir -p "$work/foreign" && echo keep > "$work/foreign/notes.txt"
  "$busrange" demo --out "$work/foreign" --quiet > /dev/null 2>&1; code=$?
  [ $code -eq 4 ] || fail "demo into a folder with other files: exit $code, expected 4"
  [ "$(cat "$work/foreign/notes.txt")" = keep ] || fail "demo touched a foreign file"
  echo "demo end to end: ok ($((wall_ms / 1000)).$((wall_ms % 1000 / 100)) s wall)"
  exit 0
fi

# busrange report on the bundled logs, with the demo route of the ECU tests.
"$busrange" route --cycle "$data/cycles/advisor/CYC_CBDBUS.csv" -o "$work/cbd_route.csv" || fail "route"
"$busrange" report --quiet --log "$data/logs" --route "$work/cbd_route.csv" -o "$work/report" > "$work/out.txt" \
  || fail "report exited $?"
grep -q "$work/report/index.html" "$work/out.txt" || fail "report does not print where index.html is"
"$busrange" evaluate --quiet --json --log "$data/logs" --route "$work/cbd_route.csv" > "$work/evaluate.json" \
  || fail "evaluate exited $?"
python3 "$here/check_report.py" "$work/report" --evaluate-json "$work/evaluate.json" || exit 1
# Again into the same report folder: allowed. Into a folder with other files: refused (4), nothing written.
"$busrange" report --quiet --log "$data/logs/dyno_seed1.log.gz" -o "$work/report" > /dev/null || fail "second report"
python3 "$here/check_report.py" "$work/report" > /dev/null || fail "the second report into the folder left the first's files"
mkdir -p "$work/foreign" && echo keep > "$work/foreign/notes.txt"
err=$("$busrange" report --quiet --log "$data/logs/dyno_seed1.log.gz" -o "$work/foreign" 2>&1 >/dev/null); code=$?
[ $code -eq 4 ] || fail "report into a foreign folder: exit $code, expected 4"
echo "$err" | grep -q "other files" || fail "foreign folder: message: $err"
[ "$(ls -A "$work/foreign")" = notes.txt ] || fail "report wrote into a foreign folder"
# Without gnuplot: a clear error (4) that names the package.
err=$(PATH=/nonexistent "$busrange" report --quiet --log "$data/logs/dyno_seed1.log.gz" -o "$work/nognuplot" 2>&1 >/dev/null); code=$?
[ $code -eq 4 ] || fail "no gnuplot: exit $code, expected 4"
echo "$err" | grep -q "gnuplot-nox" || fail "no gnuplot: message: $err"
# A report file as output over a log is refused: the folder exists and is not a folder.
err=$("$busrange" report --quiet --log "$data/logs/dyno_seed1.log.gz" -o "$data/logs/dyno_seed1.log.gz" 2>&1); code=$?
[ $code -eq 4 ] || fail "report over a log: exit $code, expected 4"
# Without gnuplot an earlier report is left whole (nothing is removed before gnuplot is found).
before=$(ls "$work/report" | sort | md5sum)
PATH=/nonexistent "$busrange" report --quiet --log "$data/logs/dyno_seed1.log.gz" -o "$work/report" 2>/dev/null
[ "$(ls "$work/report" | sort | md5sum)" = "$before" ] || fail "a report without gnuplot removed the earlier one's files"
# A log's file name cannot put a line into a gnuplot script ("!cmd" runs a shell).
mkdir -p "$work/evil" && cp "$data/logs/dyno_seed1.log.gz" "$work/evil/x"$'\n''!touch PWNED'$'\n''.log.gz'
(cd "$work" && "$busrange" report --quiet --log evil -o evil_report > /dev/null 2>&1)
[ ! -e "$work/evil_report/PWNED" ] && [ ! -e "$work/PWNED" ] || fail "a log's file name ran a shell command in gnuplot"
# A marker that is a link, or that names an input, cannot make the report write or remove it.
mkdir -p "$work/linked" && cp "$data/logs/dyno_seed1_truth.csv" "$work/precious.csv"
ln -sf ../precious.csv "$work/linked/.busrange-report"
"$busrange" report --quiet --log "$data/logs/dyno_seed1.log.gz" -o "$work/linked" > /dev/null 2>&1; code=$?
[ $code -eq 4 ] || fail "a linked marker: exit $code, expected 4"
cmp -s "$work/precious.csv" "$data/logs/dyno_seed1_truth.csv" || fail "a linked marker: the report wrote through it"
mkdir -p "$work/listed" && cp "$data/logs/dyno_seed1_truth.csv" "$work/listed/t.csv"
printf 'busrange report folder\nt.csv\n../precious.csv\nindex.html\n' > "$work/listed/.busrange-report"
"$busrange" report --quiet --log "$data/logs/dyno_seed1.log.gz" --truth "$work/listed/t.csv" -o "$work/listed" > /dev/null \
  || fail "a report into a folder whose marker lists its truth"
[ -f "$work/listed/t.csv" ] && [ -f "$work/precious.csv" ] || fail "the marker made the report remove an input"
echo "report: ok"
