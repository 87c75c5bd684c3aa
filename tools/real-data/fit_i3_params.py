#!/usr/bin/env python3
"""The BMW i3 vehicle file's fitted values, from the TUM trips (docs/real-data.md, "The vehicle
file"). Standard library only. Prints each fitted value; --ocv-csv FILE writes the cell OCV
table (data/ocv/DERIVED_i3_60Ah_cell_ocv_vs_soc.csv).

  capacity_Ah   median over trips (SoC drop >= 5 %) of -integral I dt / (SoC drop / 100)
  r_*_ohm       per 1 % bucket of the car's SoC [%]: the slope of V on I (least squares);
                median over buckets per trip; the value is the median of the summer trips (A*)
  OCV           the same fit's intercept (V at I = 0) / 96 per bucket, then per 5 % node a
                line through the buckets within +-5 %; nodes 0.35-0.85 (where the trips are);
                outside, the LG M50 NMC shape (PyBaMM Chen2020, data/ocv/) offset to join the
                fit, the offset going to 0 at 0 % and to 4.15 V at 100 %
  aux_power_W   median of -V*I - P_heat - P_AC over samples at standstill (speed < 0.1 km/h)
                with |I| < 20 A (no regen or pull-away)
  rolling_resistance  rough: at speeds >= 8 m/s, over 4 s windows with |dv/dt| <= 0.3 m/s2 and
                |grade| <= 10 % (GPS elevation over the distance driven), the wheel force from
                the measured motor torque (x 9.665 / 0.3393 m, x or / 0.97 for the gearbox)
                less M_eff dv/dt, M g grade and the spec's aero 0.5 rho CdA v^2 (CdA 0.69 m2),
                over M g: the median over all windows. GPS grade is noisy and the torque signal
                is the inverter's (check_trips.py), so this is a rough figure

Exit 77 if the data folder is missing.
"""
import argparse
import collections
import glob
import os
import statistics as st
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_trips as ct  # noqa: E402

COL_TEMP = "Battery Temperature [\u00b0C]"
COL_MIN_SOC = "min. SoC [%]"
COL_MAX_SOC = "max. SoC [%)"
LGM50 = os.path.join(ct.HERE, "..", "..", "data", "ocv", "DERIVED_LGM50_cell_ocv_vs_soc.csv")
CELLS = 96


def rolling_resistance(folder, mass=1270.0, rot=0.05, r=0.3393, gear=9.665, eta=0.97, cda=0.69):
    g, half = 9.80665, 20  # half-window 2 s at 10 Hz
    out = []
    for f in sorted(glob.glob(os.path.join(folder, "Trip*.csv"))):
        rows, _ = ct.read_trip(f, [ct.COL_T, ct.COL_V_KMH, ct.COL_TORQUE, "Elevation [m]"])
        for k in range(half, len(rows) - half):
            a, b = rows[k - half], rows[k + half]
            v = rows[k][ct.COL_V_KMH] / 3.6
            dt = b[ct.COL_T] - a[ct.COL_T]
            if v < 8.0 or dt <= 0:
                continue
            dv = (b[ct.COL_V_KMH] - a[ct.COL_V_KMH]) / 3.6 / dt
            ds = sum(rows[j][ct.COL_V_KMH] for j in range(k - half, k + half)) / 3.6 * 0.1
            grade = (b["Elevation [m]"] - a["Elevation [m]"]) / ds
            if abs(grade) > 0.1 or abs(dv) > 0.3:
                continue
            t = rows[k][ct.COL_TORQUE]
            fw = t * gear / r * (eta if t > 0 else 1.0 / eta)
            f_roll = fw - mass * (1 + rot) * dv - mass * g * grade - 0.5 * 1.225 * cda * v * v
            out.append(f_roll / (mass * g))
    return st.median(out)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folder")
    ap.add_argument("--ocv-csv", help="write the cell OCV table here")
    args = ap.parse_args(argv)
    if not os.path.isdir(args.folder):
        print(f"fit_i3_params: data folder {args.folder} is missing", file=sys.stderr)
        return 77
    cols = [ct.COL_T, ct.COL_V_KMH, ct.COL_U, ct.COL_I, ct.COL_SOC, ct.COL_HEAT, ct.COL_AC, COL_TEMP,
            COL_MIN_SOC, COL_MAX_SOC]
    caps, r_summer, aux, buckets_all, soc_window = [], [], [], [], set()
    for f in sorted(glob.glob(os.path.join(args.folder, "Trip*.csv"))):
        name = os.path.splitext(os.path.basename(f))[0]
        rows, _ = ct.read_trip(f, cols)
        ah = -sum(0.5 * (p[ct.COL_I] + q[ct.COL_I]) * (q[ct.COL_T] - p[ct.COL_T])
                  for p, q in zip(rows, rows[1:])) / 3600.0
        dsoc = rows[0][ct.COL_SOC] - rows[-1][ct.COL_SOC]
        if dsoc >= 5.0:
            caps.append(ah / (dsoc / 100.0))
        b = collections.defaultdict(list)
        for s in rows:
            b[round(s[ct.COL_SOC])].append((s[ct.COL_I], s[ct.COL_U]))
            soc_window.add((s[COL_MIN_SOC], s[COL_MAX_SOC]))
            if s[ct.COL_V_KMH] < 0.1 and abs(s[ct.COL_I]) < 20.0:
                aux.append(-s[ct.COL_U] * s[ct.COL_I] - 1000.0 * (s[ct.COL_HEAT] + s[ct.COL_AC]))
        rs = []
        for soc, pts in b.items():
            if len(pts) < 200:
                continue
            a, slope, _ = ct.line_fit([p[0] for p in pts], [p[1] for p in pts])
            if slope != slope or slope <= 0:
                continue
            rs.append(slope)
            buckets_all.append((soc, a / CELLS))
        if rs:
            r = st.median(rs)
            print(f"{name}: {ah:.2f} Ah for {dsoc:.1f} % SoC ({ah / dsoc * 100 if dsoc else 0:.1f} Ah per 100 %), "
                  f"R {r:.4f} Ohm at {st.mean(s[COL_TEMP] for s in rows):.1f} degC")
            if name.startswith("TripA"):
                r_summer.append(r)
    print(f"capacity_Ah {st.median(caps):.1f} (median of {len(caps)} trips)")
    print(f"r_discharge_ohm {st.median(r_summer):.3f} (median of {len(r_summer)} summer trips)")
    print(f"aux_power_W {st.median(aux):.0f} (median of {len(aux)} standstill samples)")
    print(f"min./max. SoC columns seen: {sorted(soc_window)}")
    print(f"rolling_resistance {rolling_resistance(args.folder):.4f} (rough, median of windows)")

    per = collections.defaultdict(list)
    for soc, v in buckets_all:
        per[soc].append(v)
    med = {soc: st.median(v) for soc, v in per.items()}
    fit = {}
    for node in range(35, 90, 5):
        pts = [(s, v) for s, v in med.items() if abs(s - node) <= 5]
        a, slope, _ = ct.line_fit([p[0] for p in pts], [p[1] for p in pts])
        fit[node] = a + slope * node
    lg = {}
    with open(LGM50) as fh:
        for line in fh:
            if line[:1].isdigit():
                s, v = line.split(",")
                lg[round(float(s) * 100)] = float(v)
    d_lo, d_hi, top = fit[35] - lg[35], fit[85] - lg[85], 4.15 - lg[100]
    table = {}
    for s in range(0, 101, 5):
        if s < 35:
            table[s] = lg[s] + d_lo * s / 35
        elif s <= 85:
            table[s] = fit[s]
        else:
            table[s] = lg[s] + d_hi + (top - d_hi) * (s - 85) / 15
    print("cell_ocv_vs_soc.soc = [" + ", ".join(str(s / 100) for s in table) + "]")
    print("cell_ocv_vs_soc.ocv_V = [" + ", ".join(f"{v:.4f}".rstrip("0") for v in table.values()) + "]")
    if args.ocv_csv:
        with open(args.ocv_csv, "w", newline="\n") as out:
            out.write("# BMW i3 60 Ah (Samsung SDI NMC, 96s) cell OCV vs the car's SoC [%] / 100. DERIVED:\n"
                      "# 0.35-0.85 fitted from the TUM trips (tools/real-data/fit_i3_params.py): V at I = 0 per 1 %\n"
                      "# SoC bucket / 96; outside, the LG M50 shape (DERIVED_LGM50_cell_ocv_vs_soc.csv, PyBaMM\n"
                      f"# Chen2020, BSD-3) offset by {d_lo:+.4f} V at 0.35 (to 0 at 0) and {d_hi:+.4f} V at 0.85 (to 4.15 V at 1)\n")
            out.write("soc,ocv_V\n")
            for s, v in table.items():
                out.write(f"{s / 100:.2f},{v:.4f}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
