#!/usr/bin/env bash
# busrange import tum-i3 on a small hand-made trip: the log's decoded signals are the trip's in
# the bus's conventions (signs, aux, traction side), every message at its DBC rate, the truth's
# SoC and range truth by hand, the route profile's length and grade.
# Usage: import_cli_test.sh BUSRANGE WORK_DIR
set -u
busrange=$1 work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
# 20 s at 10 Hz: 10 m/s (36 km/h) on a 5 % climb, battery -50 A at 380 V (discharge), heater 2 kW
# (a 40 kW non-reading at 1.0 s, held), A/C 0.5 kW; SoC 80 -> 78 %; CRLF, latin-1 degree sign.
python3 - <<'PY'
rows = []
for k in range(201):
    t = k / 10
    heat = 40.04 if k == 10 else 2.0
    rows.append("%.1f;36;%.2f;100;380;-50;21;%.2f;88;%.2f;0.5;5" % (t, 500 + 0.05 * 10 * t, 80 - 2 * t / 20, heat))
head = "Time [s];Velocity [km/h];Elevation [m];Motor Torque [Nm];Battery Voltage [V];Battery Current [A];" \
       "Battery Temperature [\u00b0C];SoC [%];displayed SoC [%];Heating Power CAN [kW];AirCon Power [kW];" \
       "Ambient Temperature [\u00b0C]"
open("trip.csv", "wb").write(("\r\n".join([head] + rows) + "\r\n").encode("latin-1"))
PY
"$busrange" import tum-i3 trip.csv -o trip.log --truth trip_truth.csv --route trip_route.csv --json > import.json \
  || fail "import exited $?"
"$busrange" log to-csv trip.log -o trip.csv.decoded > /dev/null || fail "to-csv exited $?"
python3 - <<'PY' || exit 1
import csv, json, sys
def fail(m):
    print("FAIL: " + m); sys.exit(1)
j = json.load(open("import.json"))
if j["rows"] != 201 or j["held_aux_readings"] != 1:
    fail("summary: %s" % j)
rows = list(csv.DictReader(open("trip.csv.decoded")))
def col(msg, sig):
    return [float(r[msg + "." + sig]) for r in rows if r.get(msg + "." + sig)]
def near(a, b, tol, what):
    if abs(a - b) > tol:
        fail("%s: %g, expected %g" % (what, a, b))
batt = col("BMS_BattCurrent", "BattCurrent_A")
aux = col("AuxInverter_Current", "AuxInverterCurrent_A")
motor = col("TractionInverter_Current", "MotorInverterCurrent_A")
# 20 s of 10 ms messages: 2001 each (0 ms to 20000 ms); 100 ms: 201.
if len(batt) != 2001 or len(aux) != 2001 or len(col("VehicleSpeed", "VehicleSpeed_kph")) != 201:
    fail("message counts %d %d %d" % (len(batt), len(aux), len(col("VehicleSpeed", "VehicleSpeed_kph"))))
near(batt[500], 50.0, 0.05, "battery current (discharge positive)")
near(aux[500], 2500.0 / 380, 0.05, "aux current (heater + A/C)")
near(aux[105], 2500.0 / 380, 0.05, "aux current across the 40 kW non-reading (held)")
near(motor[500], 50.0 - 2500.0 / 380, 0.06, "traction-side current")
near(col("VehicleSpeed", "VehicleSpeed_kph")[50], 36.0, 0.01, "speed")
truth = list(csv.DictReader(open("trip_truth.csv")))
near(float(truth[0]["soc"]), 0.80, 1e-9, "truth SoC (the car's, not the displayed)")
# Range truth at t = 0: (0.80 - reserve 0.10) x 200 m / 0.02 = 7.0 km (the built-in bus's reserve).
near(float(truth[0]["true_remaining_range_km"]), 0.70 * 0.2 / 0.02, 1e-3, "range truth at the start")
if truth[-1]["true_remaining_range_km"] != "":
    fail("range truth where no SoC is left to spend: %r" % truth[-1]["true_remaining_range_km"])
route = [l.split(",") for l in open("trip_route.csv") if l[0].isdigit()]
near(float(route[-1][0]), 200.0, 0.5, "route length")
near(float(route[1][2]), 0.05, 0.002, "route grade (the 5 % climb)")
print("import_cli: ok")
PY
# The same trip level: the route's grade is 0.
"$busrange" import tum-i3 trip.csv -o level.log --route level_route.csv --no-grade > /dev/null || fail "--no-grade"
awk -F, '$1 ~ /^[0-9]/ && $3 != 0 { bad = 1 } END { exit bad }' level_route.csv || fail "--no-grade: a graded route"
