#!/usr/bin/env bash
# busrange-ecu from the outside: --help, the README's exit codes and messages that name the
# file (0 ok, 2 bad command line, 3 malformed input, 4 I/O error).
set -u
ecu=$1 data=$2 work=$3
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$work" && cd "$work" || fail "no work folder $work"
log="$data/logs/dyno_seed1.log.gz"

"$ecu" --help | grep -q -- "--replay" || fail "--help does not list --replay"
"$ecu" 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "no mode: exit $code, expected 2"
"$ecu" --replay "$log" --can vcan0 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "--replay with --can: exit $code, expected 2"

"$ecu" --replay /nonexistent.log 2>err.txt; code=$?
[ $code -eq 4 ] || fail "missing log: exit $code, expected 4"
grep -q "/nonexistent.log" err.txt || fail "missing log: the message does not name the file: $(cat err.txt)"
"$ecu" --replay "$log" --route /nonexistent.csv 2>err.txt; code=$?
[ $code -eq 4 ] || fail "missing route: exit $code, expected 4"
"$ecu" --replay "$log" --out /nonexistent/dir/out.log 2>/dev/null; code=$?
[ $code -eq 4 ] || fail "unwritable --out: exit $code, expected 4"

printf 'distance_m,speed_m_s,grade\n0,10,0\n500,ten,0\n' > bad_route.csv
"$ecu" --replay "$log" --route bad_route.csv 2>err.txt; code=$?
[ $code -eq 3 ] || fail "malformed route: exit $code, expected 3"
grep -q "bad_route.csv:3:" err.txt || fail "malformed route: no file:line in: $(cat err.txt)"

# A malformed line is skipped and counted, and named by file:line.
printf 'not a candump line\n' > bad.log
"$ecu" --replay bad.log --out out.log 2>err.txt
grep -q "bad.log:1:" err.txt || fail "malformed log line: no file:line in: $(cat err.txt)"
echo "ecu_cli: ok"
