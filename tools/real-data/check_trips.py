#!/usr/bin/env python3
"""Independent checks of the raw BMW i3 trips (TUM "Battery and Heating Data in Real Driving
Cycles"; docs/real-data.md). Standard library only; nothing here uses the firmware or the model.

For each Trip*.csv in the folder:
  (a) energy: E = integral of -V*I dt (discharge positive) against the change of the car's own
      `SoC [%]` (not the displayed SoC) times the pack capacity in kWh; likewise the charge
      integral -integral of I dt against the SoC change times the capacity in Ah.
  (b) drivetrain: the measured motor torque x motor speed (from Velocity, the tyre's rolling
      radius and the gear ratio of the vehicle file) against the electrical power
      P_el = -V*I - P_heat - P_AC, in traction and in regen separately: a least-squares line
      (slope = apparent efficiency, with intercept) and the correlation.

Conventions of the files (their README): semicolon-separated, latin-1, CRLF, 10 Hz, current
negative while discharging. Rows with an empty or non-numeric field that a check needs are
skipped and counted.

Exit codes: 0 all checks pass (or no --check), 1 a check failed, 2 bad usage or unreadable
file, 77 the data folder is missing (the tests skip).
"""
import argparse
import csv
import glob
import json
import math
import os
import sys
import tomllib

COL_T = "Time [s]"
COL_V_KMH = "Velocity [km/h]"
COL_TORQUE = "Motor Torque [Nm]"
COL_U = "Battery Voltage [V]"
COL_I = "Battery Current [A]"
COL_SOC = "SoC [%]"
COL_HEAT = "Heating Power CAN [kW]"
COL_AC = "AirCon Power [kW]"

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_VEHICLE = os.path.join(HERE, "..", "..", "data", "vehicles", "bmw_i3_60ah.toml")

# Gross pack energy: BMW's figure for the 60 Ah i3 (22 kWh gross, ~19 kWh usable);
# 96 cells x 60 Ah x 3.75 V = 21.6 kWh. So 1 % SoC ~ 0.22 kWh.
DEFAULT_CAPACITY_KWH = 22.0
# The cell's rated capacity (Samsung SDI 60 Ah), for the charge check.
DEFAULT_CAPACITY_AH = 60.0

# Samples below this speed carry no traction information (the motor speed is ~0).
MIN_SPEED_M_S = 1.0
# Mechanical powers below this are neither clear traction nor clear regen.
MIN_MECH_W = 1000.0


def read_trip(path, columns):
    """Rows of the named columns as floats: (list of dicts, skipped row count)."""
    with open(path, encoding="latin-1", newline="") as fh:
        reader = csv.reader(fh, delimiter=";")
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise ValueError(f"{path}: empty file")
        index = {}
        for c in columns:
            if c not in header:
                raise ValueError(f"{path}: no column '{c}'")
            index[c] = header.index(c)
        rows, skipped = [], 0
        for row in reader:
            if not row:
                continue
            try:
                rows.append({c: float(row[i]) for c, i in index.items()})
            except (ValueError, IndexError):
                skipped += 1
    return rows, skipped


def line_fit(xs, ys):
    """Least-squares y = a + b x: (a, b, Pearson r)."""
    n = len(xs)
    if n < 3:
        return float("nan"), float("nan"), float("nan")
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    syy = sum((y - my) ** 2 for y in ys)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    if sxx <= 0 or syy <= 0:
        return float("nan"), float("nan"), float("nan")
    b = sxy / sxx
    return my - b * mx, b, sxy / math.sqrt(sxx * syy)


def load_vehicle(path):
    with open(path, "rb") as fh:
        v = tomllib.load(fh)
    w = v.get("wheel", {})
    r = w["tire_radius_m"] * w.get("effective_radius_factor", 0.95)
    ratio = v["final_drive"]["final_drive_ratio"]  # wheel speed / motor speed
    return {"rolling_radius_m": r, "final_drive_ratio": ratio}


def check_trip(path, veh, capacity_kwh, capacity_ah):
    cols = [COL_T, COL_V_KMH, COL_TORQUE, COL_U, COL_I, COL_SOC, COL_HEAT, COL_AC]
    rows, skipped = read_trip(path, cols)
    if len(rows) < 10:
        raise ValueError(f"{path}: fewer than 10 usable rows")
    energy_j = charge_as = dist_m = 0.0
    trac_x, trac_y, regen_x, regen_y = [], [], [], []
    for k in range(1, len(rows)):
        p, q = rows[k - 1], rows[k]
        dt = q[COL_T] - p[COL_T]
        if not (0.0 < dt <= 1.0):  # a gap or a repeated time: no integration across it
            continue
        # Trapezoid on -V*I and -I (discharge positive).
        energy_j += 0.5 * (-p[COL_U] * p[COL_I] - q[COL_U] * q[COL_I]) * dt
        charge_as += 0.5 * (-p[COL_I] - q[COL_I]) * dt
        dist_m += 0.5 * (p[COL_V_KMH] + q[COL_V_KMH]) / 3.6 * dt
    for s in rows:
        v = s[COL_V_KMH] / 3.6
        if v < MIN_SPEED_M_S:
            continue
        omega_m = v / veh["rolling_radius_m"] / veh["final_drive_ratio"]
        p_mech = s[COL_TORQUE] * omega_m
        p_el = -s[COL_U] * s[COL_I] - 1000.0 * (s[COL_HEAT] + s[COL_AC])
        if p_mech > MIN_MECH_W:
            trac_x.append(p_el)
            trac_y.append(p_mech)
        elif p_mech < -MIN_MECH_W:
            regen_x.append(p_mech)
            regen_y.append(p_el)
    soc0, soc1 = rows[0][COL_SOC], rows[-1][COL_SOC]
    dsoc = soc0 - soc1  # percent, positive when discharged
    e_kwh = energy_j / 3.6e6
    ah = charge_as / 3600.0
    ta, tb, tr = line_fit(trac_x, trac_y)  # P_mech = a + b P_el: b = mech out per el in
    ra, rb, rr = line_fit(regen_x, regen_y)  # P_el = a + b P_mech: b = el out per mech in
    return {
        "trip": os.path.splitext(os.path.basename(path))[0],
        "rows": len(rows),
        "skipped_rows": skipped,
        "duration_s": rows[-1][COL_T] - rows[0][COL_T],
        "distance_km": dist_m / 1000.0,
        "soc_start_pct": soc0,
        "soc_end_pct": soc1,
        "dsoc_pct": dsoc,
        "energy_kWh": e_kwh,
        "kWh_per_km": e_kwh / (dist_m / 1000.0) if dist_m > 0 else float("nan"),
        "kWh_per_pct_soc": e_kwh / dsoc if dsoc else float("nan"),
        "energy_ratio": e_kwh / (dsoc / 100.0 * capacity_kwh) if dsoc else float("nan"),
        "charge_Ah": ah,
        "charge_ratio": ah / (dsoc / 100.0 * capacity_ah) if dsoc and capacity_ah else float("nan"),
        "traction": {"n": len(trac_x), "slope": tb, "intercept_W": ta, "r": tr},
        "regen": {"n": len(regen_x), "slope": rb, "intercept_W": ra, "r": rr},
    }


def spread(values):
    vals = sorted(v for v in values if not math.isnan(v))
    if not vals:
        return {}
    n = len(vals)
    med = vals[n // 2] if n % 2 else 0.5 * (vals[n // 2 - 1] + vals[n // 2])
    mean = sum(vals) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (n - 1)) if n > 1 else 0.0
    return {"n": n, "min": vals[0], "median": med, "max": vals[-1], "mean": mean, "sd": sd}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folder", help="folder with the Trip*.csv files")
    ap.add_argument("--vehicle", default=DEFAULT_VEHICLE, help="vehicle TOML (tyre, gear ratio, capacity_Ah)")
    ap.add_argument("--capacity-kwh", type=float, default=DEFAULT_CAPACITY_KWH,
                    help="pack energy per 100 %% SoC for check (a), default %(default)s kWh")
    ap.add_argument("--capacity-ah", type=float, default=DEFAULT_CAPACITY_AH,
                    help="pack charge per 100 %% SoC for check (a), default %(default)s Ah")
    ap.add_argument("--json", action="store_true", help="print JSON instead of the table")
    ap.add_argument("--check", action="store_true", help="assert the bands below (exit 1 if not)")
    ap.add_argument("--min-dsoc", type=float, default=5.0, help="trips with a smaller SoC drop are not banded (%%)")
    ap.add_argument("--band", type=float, default=0.15, help="energy and charge ratios within 1 +- band")
    ap.add_argument("--outlier", action="append", default=[],
                    help="TRIP:BAND, a trip known to fall outside --band, held to its own band instead")
    ap.add_argument("--trac-slope", default="0.85:1.00", help="traction slope band LO:HI")
    ap.add_argument("--regen-slope", default="0.85:1.05", help="regen slope band LO:HI")
    ap.add_argument("--min-r", type=float, default=0.93, help="least correlation of each fit")
    args = ap.parse_args(argv)

    if not os.path.isdir(args.folder):
        print(f"check_trips: data folder {args.folder} is missing: the real-data checks are skipped "
              "(the BMW i3 trips are not in the repository; see docs/real-data.md)", file=sys.stderr)
        return 77
    files = sorted(glob.glob(os.path.join(args.folder, "Trip*.csv")))
    if not files:
        print(f"check_trips: no Trip*.csv in {args.folder}: skipped", file=sys.stderr)
        return 77
    try:
        veh = load_vehicle(args.vehicle)
        trips = [check_trip(f, veh, args.capacity_kwh, args.capacity_ah) for f in files]
    except (OSError, ValueError, KeyError, tomllib.TOMLDecodeError) as e:
        print(f"check_trips: {e}", file=sys.stderr)
        return 2

    banded = [t for t in trips if t["dsoc_pct"] >= args.min_dsoc]
    summary = {
        "capacity_kWh": args.capacity_kwh,
        "capacity_Ah": args.capacity_ah,
        "rolling_radius_m": veh["rolling_radius_m"],
        "gear_ratio": 1.0 / veh["final_drive_ratio"],
        "energy_ratio": spread(t["energy_ratio"] for t in banded),
        "charge_ratio": spread(t["charge_ratio"] for t in banded),
        "kWh_per_pct_soc": spread(t["kWh_per_pct_soc"] for t in banded),
        "traction_slope": spread(t["traction"]["slope"] for t in banded),
        "regen_slope": spread(t["regen"]["slope"] for t in banded),
        "traction_r": spread(t["traction"]["r"] for t in banded),
        "regen_r": spread(t["regen"]["r"] for t in banded),
    }

    failures = []
    if args.check:
        outliers = {}
        for o in args.outlier:
            name, _, band = o.partition(":")
            outliers[name] = float(band)
        lo_t, hi_t = (float(x) for x in args.trac_slope.split(":"))
        lo_r, hi_r = (float(x) for x in args.regen_slope.split(":"))
        for t in trips:
            name = t["trip"]
            if t["dsoc_pct"] < args.min_dsoc:
                continue  # too short: one 0.1 % SoC step is too large a part of the drop
            band = outliers.get(name, args.band)
            for key in ("energy_ratio", "charge_ratio"):
                if not abs(t[key] - 1.0) <= band:
                    failures.append(f"{name}: {key} {t[key]:.3f} outside 1 +- {band}")
            if name in outliers and abs(t["energy_ratio"] - 1.0) <= args.band:
                failures.append(f"{name}: listed as an outlier but its energy ratio "
                                f"{t['energy_ratio']:.3f} is within 1 +- {args.band}: drop it from the list")
            tr, rg = t["traction"], t["regen"]
            if not lo_t <= tr["slope"] <= hi_t:
                failures.append(f"{name}: traction slope {tr['slope']:.3f} outside {lo_t}..{hi_t}")
            if not lo_r <= rg["slope"] <= hi_r:
                failures.append(f"{name}: regen slope {rg['slope']:.3f} outside {lo_r}..{hi_r}")
            for what, fit in (("traction", tr), ("regen", rg)):
                if not fit["r"] >= args.min_r:
                    failures.append(f"{name}: {what} correlation {fit['r']:.3f} below {args.min_r}")
        for name in outliers:
            if name not in {t["trip"] for t in trips}:
                failures.append(f"{name}: listed as an outlier but not in the folder")

    if args.json:
        print(json.dumps({"trips": trips, "summary": summary, "failures": failures}, indent=2))
    else:
        print(f"capacity {args.capacity_kwh} kWh per 100 % SoC (1 % = {args.capacity_kwh / 100:.3f} kWh), "
              f"{args.capacity_ah} Ah; rolling radius {veh['rolling_radius_m']:.4f} m, "
              f"gear ratio {1.0 / veh['final_drive_ratio']:.3f}")
        print(f"{'trip':8} {'km':>6} {'dSoC%':>6} {'kWh':>6} {'kWh/km':>6} {'kWh/%':>6} {'E/C':>6} {'Ah/C':>6} "
              f"{'trac':>6} {'r':>6} {'regen':>6} {'r':>6}")
        for t in trips:
            print(f"{t['trip']:8} {t['distance_km']:6.2f} {t['dsoc_pct']:6.1f} {t['energy_kWh']:6.3f} "
                  f"{t['kWh_per_km']:6.3f} {t['kWh_per_pct_soc']:6.3f} {t['energy_ratio']:6.3f} "
                  f"{t['charge_ratio']:6.3f} {t['traction']['slope']:6.3f} {t['traction']['r']:6.3f} "
                  f"{t['regen']['slope']:6.3f} {t['regen']['r']:6.3f}")
        for key in ("energy_ratio", "charge_ratio", "kWh_per_pct_soc", "traction_slope", "regen_slope"):
            s = summary[key]
            if s:
                print(f"{key:16} n {s['n']:2d}  min {s['min']:.3f}  median {s['median']:.3f}  "
                      f"max {s['max']:.3f}  sd {s['sd']:.3f}")
        for f in failures:
            print("FAIL " + f)
        if args.check:
            print(f"check_trips: {len(trips)} trips, {len(failures)} check(s) failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
