#!/usr/bin/env bash
# busrange simulate from the outside: a good run, --json, and bad input with its exit code.
set -u
busrange=$1 data=$2 work=$3
fail() { echo "FAIL: $*"; exit 1; }

"$busrange" simulate --help | grep -q -- "--cycle" || fail "--help does not list --cycle"

out=$("$busrange" simulate --cycle "$data/cycles/advisor/CYC_MANHATTAN.csv" --aux-kw 5 \
      --trace "$work/manhattan_trace.csv" --json) || fail "simulate failed"
echo "$out" | /usr/bin/python3 -c '
import json, sys
d = json.load(sys.stdin)
assert 1.4 <= d["net_kWh_per_mi"] <= 2.8, d["net_kWh_per_mi"]
assert d["steps"] == 108900, d["steps"]
' || fail "JSON summary: $out"
rows=$(wc -l < "$work/manhattan_trace.csv")
[ "$rows" -eq 108901 ] || fail "trace has $rows lines, expected 108900 rows + header"
head -1 "$work/manhattan_trace.csv" | grep -q "^time_s,cycle_speed_m_s,speed_m_s,accel_m_s2,wheel_force_N,motor_torque_Nm,motor_speed_rad_s,p_em_W,battery_current_A,battery_voltage_V,soc$" \
  || fail "trace header"

printf 'time_s,speed_mph\n0,0\n1,abc\n' > "$work/bad.csv"
err=$("$busrange" simulate --cycle "$work/bad.csv" --no-trace 2>&1 >/dev/null); code=$?
[ $code -eq 3 ] || fail "bad cycle: exit $code, expected 3"
echo "$err" | grep -q "bad.csv:3:" || fail "bad cycle: message does not name file:line: $err"

"$busrange" simulate --cycle /nonexistent.csv --no-trace 2>/dev/null; code=$?
[ $code -eq 4 ] || fail "missing cycle file: exit $code, expected 4 (I/O error)"
# A missing input file is an I/O error (4) for every command that reads one; malformed is 3.
"$busrange" simulate --cycle "$data/cycles/advisor/CYC_MANHATTAN.csv" --vehicle /nonexistent.toml --no-trace 2>/dev/null; code=$?
[ $code -eq 4 ] || fail "missing vehicle file: exit $code, expected 4"
"$busrange" vehicle check /nonexistent.toml 2>/dev/null; code=$?
[ $code -eq 4 ] || fail "vehicle check of a missing file: exit $code, expected 4"
"$busrange" vbus dyno --plant /nonexistent.toml --log "$work/never.log.gz" 2>/dev/null; code=$?
[ $code -eq 4 ] || fail "vbus with a missing plant file: exit $code, expected 4"
[ ! -e "$work/never.log.gz" ] || fail "vbus wrote a log although its plant file is missing"
"$busrange" simulate --cycle "$data/cycles/advisor/CYC_MANHATTAN.csv" --initial-soc 2 --no-trace 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "bad option: exit $code, expected 2"
# busrange vehicle: the dump of the built-in bus is the bundled default file; bad files fail.
"$busrange" vehicle dump | cmp -s - "$data/vehicles/xcelsior_charge_ng40.toml" || fail "vehicle dump differs from the bundled file"
"$busrange" vehicle check "$data/vehicles/xcelsior_full_load.toml" | grep -q "parameter hash 0x" || fail "vehicle check"
printf '[body]\ncurb_mass_kg = -1.0\n' > "$work/bad.toml"
err=$("$busrange" vehicle check "$work/bad.toml" 2>&1 >/dev/null); code=$?
[ $code -eq 3 ] || fail "bad vehicle: exit $code, expected 3"
echo "$err" | grep -q "bad.toml:2:" || fail "bad vehicle: message does not name file:line: $err"
# --regen piml: the bundled network by default, or a weights file (one that is not one is
# malformed input, 3); the network regenerates other energy than the table.
table=$("$busrange" simulate --cycle "$data/cycles/advisor/CYC_MANHATTAN.csv" --no-trace --json) || fail "table run"
piml=$("$busrange" simulate --cycle "$data/cycles/advisor/CYC_MANHATTAN.csv" --regen piml --no-trace --json) || fail "piml run"
echo "$piml" | grep -q '"regen":"network"' || fail "--regen piml did not run the network: $piml"
echo "$table" | grep -q '"regen":"table"' || fail "the default is not the table: $table"
r_table=$(echo "$table" | sed 's/.*"regenerated_kWh":\([0-9.e-]*\).*/\1/')
r_piml=$(echo "$piml" | sed 's/.*"regenerated_kWh":\([0-9.e-]*\).*/\1/')
[ "$r_table" != "$r_piml" ] || fail "PIML and PBM regenerate the same energy ($r_table kWh)"
# In float (the ECU's kernel) the weights file and the built-in network give the same bits.
a=$("$busrange" simulate --cycle "$data/cycles/advisor/CYC_MANHATTAN.csv" --float --regen piml --no-trace --json)
b=$("$busrange" simulate --cycle "$data/cycles/advisor/CYC_MANHATTAN.csv" --float --regen piml --weights "$data/nn/regen_compact_soc.brnn" --no-trace --json)
[ "$a" = "$b" ] || fail "the bundled weights file is not the built-in network"
"$busrange" simulate --cycle "$data/cycles/advisor/CYC_MANHATTAN.csv" --weights "$work/bad.csv" --no-trace 2>/dev/null; code=$?
[ $code -eq 2 ] || fail "--weights without --regen piml: exit $code, expected 2"
err=$("$busrange" simulate --cycle "$data/cycles/advisor/CYC_MANHATTAN.csv" --regen piml --weights "$work/bad.csv" --no-trace 2>&1 >/dev/null); code=$?
[ $code -eq 3 ] || fail "--weights of a CSV: exit $code, expected 3"
echo "$err" | grep -q "bad.csv: not a busrange weights file" || fail "--weights of a CSV: message: $err"
echo "simulate_cli: ok"
