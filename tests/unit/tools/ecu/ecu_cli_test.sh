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
# --vehicle and --config (docs/config.md): loaded, their hash in Est_Version and --json;
# errors name the file, line and key. 60 s of the dyno log keep it short.
zcat "$log" | head -30000 > short.log
json_hash() { sed -n 's/.*"param_hash": "\(0x[0-9a-f]*\)".*/\1/p' "$1"; }
bus_hash() {  # Est_Version (id 18FF2780): ParamHash, bits 20-51 (Intel)
  awk '$3 ~ /^18FF2780#/ { split($3, p, "#"); print p[2]; exit }' "$1" | python3 -c '
import sys; d = bytes.fromhex(sys.stdin.read().strip()); print("0x%08x" % ((int.from_bytes(d, "little") >> 20) & 0xFFFFFFFF))'
}
"$ecu" --replay short.log --json --out built_in.log > built_in.json || fail "built-in run"
# What was learnt of the bus, in the summary: valid JSON, R0 null until learnt, the priors otherwise.
python3 -c '
import json, sys
d = json.load(open("built_in.json"))
assert d["r0_learnt_mohm"] is None or d["r0_learnt_mohm"] > 0, d["r0_learnt_mohm"]
assert d["heater_learnt"] in (True, False) and d["heater_W"] > 0, d["heater_W"]
assert 0 < d["bms_knee_soc"] <= 1, d["bms_knee_soc"]
' || fail "--json: the learnt values missing or out of range"
"$ecu" --replay short.log --json --out files.log --vehicle "$data/vehicles/xcelsior_charge_ng40.toml" \
  --config "$data/config/estimator_default.toml" > files.json || fail "--vehicle/--config with the default files"
grep -q '"config_source": 2' files.json || fail "--config: config_source is not 2 (file): $(cat files.json)"
[ "$(json_hash files.json)" = "$(bus_hash files.log)" ] || fail "Est_Version ParamHash $(bus_hash files.log) is not the loaded hash $(json_hash files.json)"
grep -q '"config_source": 1' built_in.json || fail "no --vehicle/--config: config_source is not 1 (the generated table)"
[ "$(json_hash built_in.json)" = "$(json_hash files.json)" ] || fail "the generated table's hash $(json_hash built_in.json) is not that of the default files $(json_hash files.json)"
printf '[thermal]\nheater_W = 4000.0\n' > other.toml
"$ecu" --replay short.log --json --out other.log --config other.toml > other.json || fail "--config other.toml"
[ "$(json_hash other.json)" != "$(json_hash files.json)" ] || fail "another configuration, the same hash"
[ "$(bus_hash other.log)" = "$(json_hash other.json)" ] || fail "Est_Version does not carry the other configuration's hash"
"$ecu" --replay short.log --json --out heavy.log --vehicle "$data/vehicles/xcelsior_full_load.toml" > heavy.json || fail "--vehicle full load"
[ "$(json_hash heavy.json)" != "$(json_hash files.json)" ] || fail "another vehicle, the same hash"
printf '[thermal]\nheater_W = 4000.0\n\n[window]\nlength_km = 20\n' > bad.toml
"$ecu" --replay short.log --config bad.toml 2>err.txt; code=$?
[ $code -eq 3 ] || fail "malformed --config: exit $code, expected 3"
grep -q 'bad.toml:5:1: unknown key "length_km" in \[window\]' err.txt || fail "malformed --config: no file:line:key in: $(cat err.txt)"
printf '[battery]\ncapacity_Ah = -3\n' > bad_vehicle.toml
"$ecu" --replay short.log --vehicle bad_vehicle.toml 2>err.txt; code=$?
[ $code -eq 3 ] || fail "malformed --vehicle: exit $code, expected 3"
grep -q 'bad_vehicle.toml:2:.*capacity_Ah' err.txt || fail "malformed --vehicle: no file:line:key in: $(cat err.txt)"
"$ecu" --replay short.log --config /nonexistent.toml 2>err.txt; code=$?
[ $code -eq 4 ] || fail "missing --config: exit $code, expected 4"
grep -q "/nonexistent.toml" err.txt || fail "missing --config: the message does not name the file"
echo "ecu_cli: ok"
