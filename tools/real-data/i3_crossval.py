#!/usr/bin/env python3
"""The firmware on the measured BMW i3 trips, cross-validated by trips (docs/real-data.md).

  i3_crossval.py DATA_DIR BUILD_DIR WORK_DIR [--folds 3] [--json OUT] [--check EXPECTED.json]

For every trip of DATA_DIR (the TUM dataset's TripA*/TripB*.csv): `busrange import tum-i3` makes
the candump log on the bus DBC, the truth CSV (the car's SoC [%]) and two route profiles (grade
from the smoothed elevation, and level). The trips are cut into folds, each holding summer (A)
and winter (B) trips out. Per fold, from the training trips only:
  - calibration, as the thesis calibrates from data: capacity (-integral I dt over the fall of
    the car's SoC, median over trips with >= 5 pp), pack resistance (slope of V on I within 1 pp
    SoC buckets, median) and the aux baseline (median V I - V I_aux at standstill, |I| < 20 A),
    with the heater's and the A/C's measured power as aux inputs, and the OCV table's offset at
    rest (median of a trip's first cell voltage, |I| < 20 A, less the table at its SoC: the
    table is fitted from V at I -> 0 under load, which sits below the rest voltage); written
    into a copy of the i3 vehicle file;
  - the regen network (4-16-16-1, seed 1) trained on every regen tick of the training trips
    (busrange extract, busrange-train);
then `busrange evaluate` scores the held-out trips, PBM against PIML, with the grade and level.
The electric-machine check runs `busrange simulate` over each trip's speed and grade and compares
the model's motor torque with the measured one, in traction and in regen.

--check EXPECTED.json: exit 1 if a metric's median regresses by more than 20 % of the value
recorded there (and 0.05 of its unit); exit 77 if DATA_DIR is missing.
"""
import argparse
import csv
import glob
import json
import os
import re
import statistics as st
import subprocess
import sys
import tomllib

MARGIN = 0.20


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit("i3_crossval: %s exited %d: %s" % (" ".join(cmd[:3]), r.returncode, r.stderr.strip()[-2000:]))
    return r.stdout


def read_truth(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    keys = ("time_s", "soc", "speed_m_s", "battery_current_A", "aux_current_A", "battery_voltage_V",
            "motor_torque_Nm", "grade")
    return [{k: float(r[k]) for k in keys} for r in rows]


def line_slope(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    if sxx <= 0:
        return None
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def table_at(xs, ys, x):
    for i in range(len(xs) - 1):
        if xs[i] <= x <= xs[i + 1]:
            return ys[i] + (x - xs[i]) / (xs[i + 1] - xs[i]) * (ys[i + 1] - ys[i])
    return None


def calibrate(truths, vehicle):
    """Capacity, resistance, aux baseline and the OCV's offset at rest, from training trips."""
    battery = tomllib.load(open(vehicle, "rb"))["battery"]
    soc_nodes, ocv_nodes = battery["cell_ocv_vs_soc"]["soc"], battery["cell_ocv_vs_soc"]["ocv_V"]
    cells = battery["cells_series"]
    caps, rs, aux, rest = [], [], [], []
    for rows in truths:
        first = rows[0]  # a trip starts after the car stood: the pack near rest
        if abs(first["battery_current_A"]) < 20:
            v = table_at(soc_nodes, ocv_nodes, first["soc"])
            if v is not None:
                rest.append(first["battery_voltage_V"] / cells - v)
        ah = sum(p["battery_current_A"] * (q["time_s"] - p["time_s"]) for p, q in zip(rows, rows[1:])) / 3600
        dsoc = rows[0]["soc"] - rows[-1]["soc"]
        if dsoc >= 0.05:
            caps.append(ah / dsoc)
        buckets = {}
        for r in rows:
            buckets.setdefault(round(r["soc"] * 100), []).append(r)
            if r["speed_m_s"] < 0.03 and abs(r["battery_current_A"]) < 20:
                aux.append(r["battery_voltage_V"] * (r["battery_current_A"] - r["aux_current_A"]))
        trip_rs = []
        for pts in buckets.values():
            if len(pts) < 200:
                continue
            s = line_slope([p["battery_current_A"] for p in pts], [p["battery_voltage_V"] for p in pts])
            if s is not None and s < 0:
                trip_rs.append(-s)
        if trip_rs:
            rs.append(st.median(trip_rs))
    offset = st.median(rest) if rest else 0.0
    return {"capacity_Ah": st.median(caps), "r_ohm": st.median(rs), "aux_power_W": max(0.0, st.median(aux)),
            "capacity_trips": len(caps), "r_trips": len(rs), "ocv_offset_V": offset, "ocv_trips": len(rest),
            "ocv_V": [round(v + offset, 4) if 0 < x < 1 else v for x, v in zip(soc_nodes, ocv_nodes)]}


def fold_vehicle(base, out, cal):
    text = open(base).read()
    for key, value in (("capacity_Ah", cal["capacity_Ah"]), ("r_discharge_ohm", cal["r_ohm"]),
                       ("r_charge_ohm", cal["r_ohm"]), ("aux_power_W", cal["aux_power_W"])):
        text, n = re.subn(r"^%s = [^\n#]*(#[^\n]*)?$" % key,
                          "%s = %.6g  # calibrated on this fold's training trips" % (key, value), text, flags=re.M)
        if n != 1:
            sys.exit("i3_crossval: %s: no single '%s = ' line" % (base, key))
    # The OCV table (fitted from V at I -> 0 under load) moved to the trips' rest voltages.
    text, n = re.subn(r"^cell_ocv_vs_soc\.ocv_V = \[[^\]]*\]",
                      "cell_ocv_vs_soc.ocv_V = [%s]  # + %.4f V: this fold's rest points" %
                      (", ".join("%g" % v for v in cal["ocv_V"]), cal["ocv_offset_V"]), text, flags=re.M)
    if n != 1:
        sys.exit("i3_crossval: %s: no single 'cell_ocv_vs_soc.ocv_V = ' line" % base)
    open(out, "w").write(text)


def machine_check(busrange, vehicle, trip_name, truth, work):
    """The model's motor torque over the trip's speed and grade against the measured torque."""
    cycle = os.path.join(work, trip_name + "_cycle.csv")
    with open(cycle, "w") as f:
        f.write("cycSecs,cycMps,cycGrade\n")
        for r in truth:
            f.write("%.2f,%.4f,%.5f\n" % (r["time_s"], r["speed_m_s"], r["grade"]))
    trace = os.path.join(work, trip_name + "_trace.csv")
    run([busrange, "simulate", "--cycle", cycle, "--vehicle", vehicle, "--trace", trace, "--json"])
    model = {}
    with open(trace) as f:
        for r in csv.DictReader(f):
            model[round(float(r["time_s"]) * 10)] = float(r["motor_torque_Nm"])
    out = {}
    for side, keep in (("traction", lambda m: m > 5), ("regen", lambda m: m < -5)):
        pairs = [(r["motor_torque_Nm"], model[round(r["time_s"] * 10)]) for r in truth
                 if round(r["time_s"] * 10) in model and keep(r["motor_torque_Nm"])]
        if len(pairs) < 50:
            continue
        meas, mod = zip(*pairs)
        slope = line_slope(meas, mod)
        out[side] = {"samples": len(pairs), "slope": slope,
                     "mean_measured_Nm": st.mean(meas), "mean_model_Nm": st.mean(mod),
                     "rmse_Nm": (sum((a - b) ** 2 for a, b in pairs) / len(pairs)) ** 0.5,
                     "corr": st.correlation(meas, mod)}
    return out


METRICS = [  # (name, model, key path in evaluate's model object)
    ("terminal SoC error (pp)", "terminal_soc_error_pp"),
    ("estimator SoC error, max (pp)", "estimator_soc_max_abs_error_pp"),
    ("negative-current error mean (A)", "negative_current_error.mean_A"),
    ("negative-current error STD (A)", "negative_current_error.std_A"),
    ("consumed (kWh/km)", "consumed_kWh_per_km"),
    ("consumed error (%)", "consumed_error_pct"),
    ("regenerated (kWh/km)", "regenerated_kWh_per_km"),
    ("regenerated error (%)", "regenerated_error_pct"),
    ("range error, max from 10 % (% of total)", "range.max_abs_error_pct"),
]


def get(obj, path):
    for p in path.split("."):
        if not isinstance(obj, dict) or p not in obj:
            return None
        obj = obj[p]
    return obj


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data")
    ap.add_argument("build")
    ap.add_argument("work")
    ap.add_argument("--folds", type=int, default=3)
    ap.add_argument("--json")
    ap.add_argument("--check")
    a = ap.parse_args()
    if not os.path.isdir(a.data):
        print("i3_crossval: the BMW i3 trips are not at %s (the shared data folder beside the clone): skipped" % a.data)
        return 77
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    busrange = os.path.join(a.build, "tools", "busrange", "busrange")
    train = os.path.join(a.build, "tools", "train", "busrange-train")
    base_vehicle = os.path.join(root, "data", "vehicles", "bmw_i3_60ah.toml")
    config = os.path.join(root, "data", "config", "estimator_i3.toml")  # a car's consumption bounds
    trips = sorted(glob.glob(os.path.join(a.data, "Trip*.csv")))
    if not trips:
        print("i3_crossval: no Trip*.csv in %s: skipped" % a.data)
        return 77
    os.makedirs(os.path.join(a.work, "level"), exist_ok=True)
    names = [os.path.splitext(os.path.basename(t))[0] for t in trips]
    logs = {}
    for t, n in zip(trips, names):
        base = os.path.join(a.work, n)
        run([busrange, "import", "tum-i3", t, "--vehicle", base_vehicle, "-o", base + ".log.gz", "--truth",
             base + "_truth.csv", "--route", base + "_route.csv"])
        run([busrange, "import", "tum-i3", t, "--vehicle", base_vehicle, "--no-grade", "-o",
             os.path.join(a.work, "level", n + ".log.gz"), "--route", os.path.join(a.work, "level", n + "_route.csv")])
        logs[n] = base
    print("i3_crossval: %d trips imported" % len(names), file=sys.stderr)
    truths = {n: read_truth(logs[n] + "_truth.csv") for n in names}

    summer = [n for n in names if n.startswith("TripA")]
    winter = [n for n in names if n.startswith("TripB")]
    folds = [summer[k::a.folds] + winter[k::a.folds] for k in range(a.folds)]
    rows = {}
    fold_info = []
    for k, held in enumerate(folds):
        training = [n for n in names if n not in held]
        cal = calibrate([truths[n] for n in training], base_vehicle)
        vehicle = os.path.join(a.work, "fold%d_vehicle.toml" % k)
        fold_vehicle(base_vehicle, vehicle, cal)
        run([busrange, "vehicle", "check", vehicle])
        train_csv = os.path.join(a.work, "fold%d_train.csv" % k)
        cmd = [busrange, "extract", "--vehicle", vehicle, "--inputs", "soc", "--decel-threshold", "-0.01",
               "--decel-count", "1", "-o", train_csv, "--quiet"]
        for n in training:
            cmd += ["--log", logs[n] + ".log.gz", "--truth", logs[n] + "_truth.csv"]
        run(cmd)
        weights = os.path.join(a.work, "fold%d.brnn" % k)
        run([train, "--data", train_csv, "--seed", "1", "--quiet", "--weights", weights])
        for grade in ("grade", "level"):
            cmd = [busrange, "evaluate", "--quiet", "--json", "--vehicle", vehicle, "--config", config,
                   "--weights", weights]
            for n in held:
                cmd += ["--log", logs[n] + ".log.gz", "--truth", logs[n] + "_truth.csv", "--route",
                        (logs[n] if grade == "grade" else os.path.join(a.work, "level", n)) + "_route.csv"]
            for row in json.loads(run(cmd))["logs"]:
                n = os.path.basename(row["log"]).split(".")[0]
                rows.setdefault(n, {})[grade] = row
        fold_info.append({"held_out": held, "calibration": cal})
        print("i3_crossval: fold %d of %d: held out %s; capacity %.2f Ah, R %.4f Ohm, aux %.0f W, OCV %+.4f V"
              % (k + 1, a.folds, " ".join(held), cal["capacity_Ah"], cal["r_ohm"], cal["aux_power_W"],
                 cal["ocv_offset_V"]), file=sys.stderr)

    machine = {n: machine_check(busrange, base_vehicle, n, truths[n], a.work) for n in names}

    # Per trip, and the distribution over trips.
    summary = {}
    for grade in ("grade", "level"):
        for label, path in METRICS:
            for model in ("pbm", "piml"):
                v = [get(rows[n][grade][model], path) for n in names]
                v = [x for x in v if x is not None]
                if not v:
                    continue
                s = sorted(v)
                summary["%s.%s.%s" % (grade, model, path)] = {
                    "trips": len(v), "median": st.median(v), "median_abs": st.median([abs(x) for x in v]),
                    "min": s[0], "max": s[-1], "p90_abs": sorted(abs(x) for x in v)[int(0.9 * (len(v) - 1))]}
    out = {"trips": names, "folds": fold_info, "per_trip": rows, "machine": machine, "summary": summary}
    if a.json:
        json.dump(out, open(a.json, "w"), indent=1)

    print("%-42s %-6s %9s %9s %9s %9s" % ("median over %d trips (min..max)" % len(names), "", "PBM", "PIML",
                                         "PBM lvl", "PIML lvl"))
    for label, path in METRICS:
        cells = []
        for grade in ("grade", "level"):
            for model in ("pbm", "piml"):
                s = summary.get("%s.%s.%s" % (grade, model, path))
                cells.append("%9.3f" % s["median"] if s else "%9s" % "n/a")
        print("%-42s %-6s %s" % (label, "", " ".join(cells)))
    for side in ("traction", "regen"):
        vals = [machine[n][side] for n in names if side in machine[n]]
        if vals:
            print("motor torque, model vs measured, %-8s: slope median %.3f, corr median %.3f, RMSE median %.1f Nm"
                  % (side, st.median(v["slope"] for v in vals), st.median(v["corr"] for v in vals),
                     st.median(v["rmse_Nm"] for v in vals)))

    if a.check:
        expected = json.load(open(a.check))
        failed = []
        for key, want in expected.items():
            got = summary.get(key)
            if got is None:
                failed.append("%s: not computed" % key)
                continue
            if got["median_abs"] > want * (1 + MARGIN) + 0.05:
                failed.append("%s: median |x| %.4f > %.4f (achieved %.4f + 20 %%)" % (key, got["median_abs"],
                                                                                       want * (1 + MARGIN), want))
        if failed:
            print("FAIL:\n  " + "\n  ".join(failed))
            return 1
        print("i3 cross-validation: %d medians within 20 %% of the achieved values" % len(expected))
    return 0


if __name__ == "__main__":
    sys.exit(main())
