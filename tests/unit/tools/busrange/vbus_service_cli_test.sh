#!/usr/bin/env bash
# busrange vbus service (issue 11) from the outside: --help, bad options (exit 2, message on
# stderr), a missing cycle (exit 4), the --json summary with its per-day figures, and a short
# service log (2 days of 1 lap, a 40-minute day) replayed through busrange-ecu without faults,
# with KeyState 4 Charging frames on the charger (none with --ecu-off-while-charging).
set -u
busrange=$1 ecu=$2 data=$3 work=$4
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$work" && cd "$work" || fail "no work folder $work"
cbd="$data/cycles/advisor/CYC_CBDBUS.csv"

"$busrange" vbus service --help > help.txt || fail "--help"
for opt in --days --route --layover-s --charger-kw --charge-to-soc --ecu-off-while-charging --last-day-to-reserve \
           --unannounced-route-changes --depot-rest-s --day-length-s --rest-step-s --plant --seed --log --truth --json --quiet; do
  grep -q -- "$opt" help.txt || fail "--help does not list $opt"
done

# Bad command lines: exit 2 and a message naming what is wrong, nothing on stdout.
expect_usage() {  # expect_usage REGEX ARGS...
  local regex=$1; shift
  "$busrange" vbus service --no-log --no-truth --quiet "$@" > out.txt 2> err.txt; local code=$?
  [ $code -eq 2 ] || fail "$*: exit $code, expected 2 ($(cat err.txt))"
  grep -Eq -- "$regex" err.txt || fail "$*: stderr does not match '$regex': $(cat err.txt)"
  [ ! -s out.txt ] || fail "$*: wrote to stdout: $(cat out.txt)"
}
expect_usage "--route is required"
expect_usage "--route: .*laps 0" --route "$cbd:0"
expect_usage "--route: .*route id 70000" --route "$cbd:1:70000"
expect_usage "--route: no cycle file" --route ":3"
expect_usage "--days: 0 is outside" --route "$cbd" --days 0
expect_usage "--charge-to-soc: 1.5 is outside" --route "$cbd" --charge-to-soc 1.5
expect_usage "--charger-kw: not a finite number" --route "$cbd" --charger-kw nan
expect_usage "--layover-s: -1 is outside" --route "$cbd" --layover-s -1
expect_usage "--rest-step-s: not a finite number" --route "$cbd" --rest-step-s inf
expect_usage "rest_step_s must be a whole multiple" --route "$cbd" --rest-step-s 0.015
expect_usage "not before the next key-on" --route "$cbd:3" --day-length-s 1200 --days 2
expect_usage "unknown|The following argument" --route "$cbd" --no-such-option

"$busrange" vbus service --route /nonexistent/cycle.csv --no-log --no-truth --quiet 2> err.txt; code=$?
[ $code -eq 4 ] || fail "missing cycle: exit $code, expected 4"
grep -q "/nonexistent/cycle.csv" err.txt || fail "missing cycle: the message does not name the file: $(cat err.txt)"

# A short service: 2 days of one CBD lap, 40-minute days, a small charge.
short=(--days 2 --route "$cbd:1:17" --layover-s 60 --day-length-s 2400 --depot-rest-s 120 --initial-soc 0.6
       --charge-to-soc 0.61 --quiet)
"$busrange" vbus service "${short[@]}" --log awake.log.gz --truth awake_truth.csv --json > awake.json \
  || fail "short service run: $(cat awake.json)"
python3 - awake.json <<'PY' || fail "--json summary: $(cat awake.json)"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["scenario"] == "service", j["scenario"]
days = j["days"]
assert len(days) == 2, days
d0, d1 = days
assert d0["day"] == 0 and d1["day"] == 1
assert d0["key_on_s"] == 0 and abs(d1["key_on_s"] - 2400) < 1e-6, (d0["key_on_s"], d1["key_on_s"])
for d in days:
    assert d["laps"] == 1 and 3.0 < d["distance_km"] < 3.5, d
    assert d["soc_at_key_off"] < d["soc_at_key_on"], d
assert d0["charged"] is True and d1["charged"] is False, days
assert abs(d0["charge_start_s"] - d0["key_off_s"] - 120) < 1e-6, d0
assert d0["charge_end"] == "soc" and 0.61 <= d0["soc_after_charge"] < 0.6101, d0
assert d0["charger_kWh"] > 5 and d0["charge_Ah"] > 10, d0
assert abs(d0["charger_kWh"] - j["charger_kWh"]) < 1e-6, (d0, j["charger_kWh"])
assert abs(d1["soc_at_key_on"] - d0["soc_after_charge"]) < 1e-9, days
assert abs(j["distance_km"] - d0["distance_km"] - d1["distance_km"]) < 1e-6
assert j["truth_rows"] > 2400 and j["log"] == "awake.log.gz", j
PY
head -1 awake_truth.csv | grep -q ",true_remaining_range_km,day,phase$" || fail "truth header: $(head -1 awake_truth.csv)"

# KeyState (Body_Status 18FF1821, low nibble of byte 0; the high nibble is sent as 1s).
key_count() { zcat "$1" | awk -v k="18FF1821#F$2" 'index($3, k) == 1 { n++ } END { print n + 0 }'; }
[ "$(key_count awake.log.gz 4)" -gt 1000 ] || fail "no KeyState 4 Charging frames on the charger: $(key_count awake.log.gz 4)"
[ "$(key_count awake.log.gz 2)" -gt 10000 ] || fail "too few KeyState 2 Run frames"
zcat awake.log.gz | awk '{print $3}' | grep "^18FF194A#" | cut -c10-13 | sort -u > route_ids.txt
[ "$(cat route_ids.txt)" = "1100" ] || fail "Route_Command RouteId is not 17 (0x0011): $(cat route_ids.txt)"

# Replayed through the firmware: every frame read, nothing malformed, no fault.
"$ecu" --replay awake.log.gz --json > ecu.json 2> ecu_err.txt || fail "busrange-ecu --replay: $(cat ecu_err.txt)"
python3 - ecu.json awake.json <<'PY' || fail "busrange-ecu on the service log: $(cat ecu.json)"
import json, sys
e, v = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert e["frames_received"] == v["frames"], (e["frames_received"], v["frames"])
for k in ("faults", "frames_unknown", "frames_dropped", "decode_errors", "time_backwards_count", "overrun_count", "nv_errors"):
    assert e[k] == 0, (k, e[k])
assert abs(e["virtual_s"] - v["duration_s"]) < 1, (e["virtual_s"], v["duration_s"])
assert e["nv_writes"] >= 2, e["nv_writes"]  # the key-off at the depot and the end of the replay
PY

# The ECU off on the charger: KeyState Off there, no 4 anywhere; the BMS still on the bus.
"$busrange" vbus service "${short[@]}" --ecu-off-while-charging --log off.log.gz --no-truth --json > off.json \
  || fail "--ecu-off-while-charging run"
[ "$(key_count off.log.gz 4)" -eq 0 ] || fail "--ecu-off-while-charging: $(key_count off.log.gz 4) KeyState 4 frames"
bms() { zcat "$1" | awk 'index($3, "0CFF10F3#") == 1 { n++ } END { print n + 0 }'; }
[ "$(bms off.log.gz)" -eq "$(bms awake.log.gz)" ] || fail "the BMS frames differ with the ECU off: $(bms off.log.gz) vs $(bms awake.log.gz)"
"$ecu" --replay off.log.gz --json > ecu_off.json || fail "busrange-ecu --replay off.log.gz"
grep -q '"faults": 0' ecu_off.json || fail "faults on the ECU-off log: $(cat ecu_off.json)"

# --unannounced-route-changes: two legs, RouteId of the first only; announced: both.
"$busrange" vbus service --days 1 --route "$cbd:1:5" --route "$cbd:1:6" --layover-s 0 --quiet --no-truth \
  --log two.log.gz --json > two.json || fail "two legs"
"$busrange" vbus service --days 1 --route "$cbd:1:5" --route "$cbd:1:6" --layover-s 0 --quiet --no-truth \
  --unannounced-route-changes --log two_hidden.log.gz > /dev/null || fail "two legs, unannounced"
ids() { zcat "$1" | awk '{print $3}' | grep "^18FF194A#" | cut -c10-13 | sort -u | tr '\n' ' '; }
[ "$(ids two.log.gz)" = "0500 0600 " ] || fail "announced legs: RouteIds $(ids two.log.gz)"
[ "$(ids two_hidden.log.gz)" = "0500 " ] || fail "unannounced legs: RouteIds $(ids two_hidden.log.gz)"
grep -q '"laps":2' two.json || fail "two legs: not 2 laps: $(cat two.json)"
echo "vbus service CLI: all checks passed"
