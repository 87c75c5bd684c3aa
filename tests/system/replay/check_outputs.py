#!/usr/bin/python3
"""Independent checks of busrange-ecu's output log (the Est_* frames of a replay).

Nothing here uses the project's generated code: the signal layout comes from the DBC via
canmatrix, bits are unpacked and the CRC-8 is computed here, and the physical checks
compare with the plant's truth CSV (docs/vbus.md), not with a previous run.

  frames     every frame is an Est_* message of 8 bytes; Checksum = CRC-8 SAE J1850 over
             the 29-bit id (4 bytes big-endian) and bytes 0..6; AliveCounter +1 mod 16
  timing     every message at its GenMsgCycleTime, +-1 tick (10 ms), none missing; with
             --timing-tol F (real-time runs, e.g. in a VM): each message's count within F of
             span / cycle, and at most 5 % of its intervals more than F x cycle off
  ranges     every signal inside its DBC [min|max]; no J1939 NotAvailable/Error/out-of-range
             raw, except RouteCanComplete = NotAvailable (the replay has no route profile) and
             the SoC and range signals NotAvailable in the first second, before the first
             voltage has given the SoC (never after a valid Est_Soc)
  soc        SocMeasured_pct within --soc-pp of the truth's soc (after the first voltage)
  energy     EnergyConsumed - EnergyRegenerated within --energy-tol of the truth's integral
             of battery_voltage_V x battery_current_A; TripDistance_km against distance_m
  consumption (from 1 km of true distance) ConsumptionTrip_kWhPerKm within --consumption-tol of
             the truth's net energy over its distance, ConsumptionRolling_kWhPerKm of the same
             over the last 20 km of true distance (the estimator's window.length_m)
  range      (from 2 km) RangeRemaining_km against a recomputation from the truth: the usable
             energy from the true SoC down to the reserve (capacity x integral of the pack OCV,
             from the vehicle file, --vehicle) over the truth's consumption over the last 20 km;
             within --range-tol once the true distance is 5 km or more (window.measured_ramp_m:
             before that the estimator blends in its model's rate by design), within
             --range-tol-early before (drive_cbd_seed1 ends at 3.2 km: its model weight is 0.36);
             RangeLow <= RangeRemaining <= RangeHigh
  faults     (--clean) no stale/range/jump fault of the core inputs (mask bits 0-6) after
             the start and CurrentSource Measured throughout; --stale-tol F allows stale bits
             (and a fallback) in at most F of the Est_Status frames (real-time runs: an input
             that really pauses > 3 cycles, e.g. the player in a VM, is stale); range/jump stay 0

Usage: check_outputs.py --dbc DBC --out OUT.log[.gz] --truth TRUTH.csv [--vehicle VEHICLE.toml] [options]
Prints the measured worst errors; exit 1 with the failures listed.
"""
import argparse
import bisect
import csv
import gzip
import math
import os
import sys
import tomllib

import canmatrix.formats

# The CRC-8 of the Est_* frames, written once (the HIL comparer's, python3 stdlib only).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "hil"))
from compare_outputs import crc8_j1850  # noqa: E402

EPOCH_S = 1700000000.0  # truth time_s is relative to the log's epoch (docs/vbus.md)
TICK_S = 0.01


def read_log(path):
    opener = gzip.open if path.endswith(".gz") else open
    frames = []
    with opener(path, "rt") as f:
        for line in f:
            ts, _iface, frame = line.split()
            can_id, data = frame.split("#")
            frames.append((float(ts.strip("()")), int(can_id, 16), bytes.fromhex(data)))
    return frames


def read_truth(path):
    t, soc, dist, net = [], [], [], []
    e = 0.0
    with open(path, newline="") as f:
        prev = None
        for row in csv.DictReader(f):
            ts = float(row["time_s"])
            p = float(row["battery_voltage_V"]) * float(row["battery_current_A"])
            if prev is not None:
                e += 0.5 * (p + prev[1]) * (ts - prev[0])
            prev = (ts, p)
            t.append(ts)
            soc.append(float(row["soc"]))
            dist.append(float(row["distance_m"]))
            net.append(e)
    return t, soc, dist, net


class Pack:
    """The usable energy from the vehicle file alone (not the project's code)."""

    def __init__(self, path):
        with open(path, "rb") as f:
            v = tomllib.load(f)
        b = v["battery"]
        self.soc, self.ocv = b["cell_ocv_vs_soc"]["soc"], b["cell_ocv_vs_soc"]["ocv_V"]
        self.cells = b["cells_series"]
        self.capacity_As = b["capacity_Ah"] * 3600.0
        self.reserve = v["range"]["reserve_soc"]

    def usable_J(self, soc):
        # Trapezoids on a 400-step grid of the piecewise-linear cell curve.
        if soc <= self.reserve:
            return 0.0
        n, e = 400, 0.0
        for i in range(n):
            a = self.reserve + (soc - self.reserve) * i / n
            b = self.reserve + (soc - self.reserve) * (i + 1) / n
            e += 0.5 * (interp(self.soc, self.ocv, a) + interp(self.soc, self.ocv, b)) * (b - a)
        return e * self.cells * self.capacity_As


def interp(ts, ys, x):
    i = bisect.bisect_left(ts, x)
    if i <= 0:
        return ys[0]
    if i >= len(ts):
        return ys[-1]
    w = (x - ts[i - 1]) / (ts[i] - ts[i - 1])
    return ys[i - 1] + w * (ys[i] - ys[i - 1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--truth", required=True)
    ap.add_argument("--soc-pp", type=float, default=1.0)
    ap.add_argument("--energy-tol", type=float, default=0.02, help="relative, plus 0.1 kWh of quantisation")
    ap.add_argument("--distance-tol", type=float, default=0.02, help="relative, plus 0.05 km")
    ap.add_argument("--vehicle", default=None, help="the vehicle file (default: data/vehicles/xcelsior_charge_ng40.toml)")
    ap.add_argument("--consumption-tol", type=float, default=0.03, help="relative")
    ap.add_argument("--range-tol", type=float, default=0.05, help="relative, from 5 km of true distance")
    ap.add_argument("--range-tol-early", type=float, default=0.25, help="relative, from 2 km to 5 km")
    ap.add_argument("--clean", action="store_true", help="dyno-mode log: no faults of the core inputs")
    ap.add_argument("--stale-tol", type=float, default=None,
                    help="with --clean: share of Est_Status frames allowed to show a stale core input")
    ap.add_argument("--epoch", type=float, default=EPOCH_S, help="the output log's time of the truth's t = 0")
    ap.add_argument("--timing-tol", type=float, default=None,
                    help="relative timing tolerance for real-time runs (counts, not each interval)")
    a = ap.parse_args()

    db = canmatrix.formats.loadp_flat(a.dbc)
    est = {f.arbitration_id.id: f for f in db.frames if f.name.startswith("Est_")}
    frames = read_log(a.out)
    truth_t, truth_soc, truth_dist, truth_net = read_truth(a.truth)
    root = os.path.dirname(os.path.dirname(os.path.abspath(a.dbc)))
    pack = Pack(a.vehicle or os.path.join(root, "data", "vehicles", "xcelsior_charge_ng40.toml"))
    window_m = 20000.0
    fail = []
    worst = {"soc_pp": 0.0, "energy_kWh": 0.0, "distance_km": 0.0, "interval_ms": 0.0, "consumption": 0.0,
             "range": 0.0, "range_early": 0.0}

    def truth_rate(rel, whole_trip):
        """The truth's net energy per metre (J/m) over the trip or the last window_m."""
        d, e = interp(truth_t, truth_dist, rel), interp(truth_t, truth_net, rel)
        d0 = 0.0 if whole_trip else max(0.0, d - window_m)
        e0 = 0.0
        if d0 > 0.0:
            i = min(bisect.bisect_left(truth_dist, d0), len(truth_dist) - 1)
            e0 = truth_net[i]
        return (e - e0) / (d - d0) if d > d0 else 0.0

    def bad(msg):
        if len(fail) < 30:
            fail.append(msg)

    last = {}  # id -> (time, alive)
    status_n = stale_n = 0  # --clean: Est_Status frames checked, with a stale core input
    intervals, off = {}, {}  # --timing-tol: per id, intervals and those beyond the tolerance
    counts = {i: 0 for i in est}
    t_first = frames[0][0] if frames else 0.0
    soc_known = False  # a valid SocMeasured_pct has been sent
    no_soc_yet = {"SocMeasured_pct", "SocModel_pct", "RangeRemaining_km", "RangeLow_km", "RangeHigh_km"}
    t_last = frames[-1][0] if frames else 0.0
    for ts, can_id, data in frames:
        f = est.get(can_id)
        if f is None:
            bad(f"{ts:.6f}: id {can_id:08X} is not an Est_* message")
            continue
        counts[can_id] += 1
        if len(data) != 8:
            bad(f"{ts:.6f} {f.name}: length {len(data)}")
            continue
        if data[7] != crc8_j1850(can_id.to_bytes(4, "big") + data[:7]):
            bad(f"{ts:.6f} {f.name}: checksum {data[7]:02X}")
        word = int.from_bytes(data, "little")
        v = {}
        for s in f.signals:
            raw = (word >> s.start_bit) & ((1 << s.size) - 1)
            phys = raw * float(s.factor) + float(s.offset)
            v[s.name] = phys
            if s.name == "SocMeasured_pct" and raw < 0xFB00:
                soc_known = True
            if s.name in no_soc_yet and raw == 0xFF00 and not soc_known and ts - t_first <= 1.0:
                continue  # NotAvailable: no voltage yet
            if not math.isfinite(phys) or phys < float(s.min) - 1e-9 or phys > float(s.max) + 1e-9:
                if not (s.name == "RouteCanComplete" and raw == 3):
                    bad(f"{ts:.6f} {f.name}.{s.name} = {phys} outside [{s.min}|{s.max}] (raw {raw:#x})")
            if s.size == 16 and s.name != "TickOverrunCount" and raw >= 0xFB00:  # J1939Word signals
                bad(f"{ts:.6f} {f.name}.{s.name}: raw {raw:#x} is NotAvailable/Error/out of range")
            if s.name == "CurrentSource" and raw > 2:
                bad(f"{ts:.6f} CurrentSource NotAvailable")
        alive = v["AliveCounter"]
        cycle_s = f.cycle_time / 1000.0
        if can_id in last:
            t0, a0 = last[can_id]
            if alive != (a0 + 1) % 16:
                bad(f"{ts:.6f} {f.name}: AliveCounter {alive:.0f} after {a0:.0f}")
            dt = ts - t0
            worst["interval_ms"] = max(worst["interval_ms"], abs(dt - cycle_s) * 1e3)
            if a.timing_tol is not None:
                intervals[can_id] = intervals.get(can_id, 0) + 1
                if abs(dt - cycle_s) > a.timing_tol * cycle_s:
                    off[can_id] = off.get(can_id, 0) + 1
            elif abs(dt - cycle_s) > TICK_S + 1e-6:
                bad(f"{ts:.6f} {f.name}: interval {dt * 1e3:.1f} ms, cycle {f.cycle_time} ms")
        last[can_id] = (ts, alive)
        rel = ts - a.epoch
        if f.name == "Est_Soc" and ts - t_first > 1.0:
            err = abs(v["SocMeasured_pct"] - 100.0 * interp(truth_t, truth_soc, rel))
            worst["soc_pp"] = max(worst["soc_pp"], err)
            if err > a.soc_pp:
                bad(f"{ts:.6f} SocMeasured_pct {v['SocMeasured_pct']:.3f}, truth {100 * interp(truth_t, truth_soc, rel):.3f}")
        if f.name == "Est_Energy":
            net = v["EnergyConsumed_kWh"] - v["EnergyRegenerated_kWh"]
            ref = interp(truth_t, truth_net, rel) / 3.6e6
            err = abs(net - ref)
            worst["energy_kWh"] = max(worst["energy_kWh"], err)
            if err > 0.1 + a.energy_tol * abs(ref):
                bad(f"{ts:.6f} net energy {net:.3f} kWh, truth {ref:.3f} kWh")
            dist = interp(truth_t, truth_dist, rel) / 1000.0
            err = abs(v["TripDistance_km"] - dist)
            worst["distance_km"] = max(worst["distance_km"], err)
            if err > 0.05 + a.distance_tol * dist:
                bad(f"{ts:.6f} TripDistance_km {v['TripDistance_km']:.3f}, truth {dist:.3f}")
        true_m = interp(truth_t, truth_dist, rel)
        if f.name == "Est_Consumption" and true_m >= 1000.0:
            for name, whole in (("ConsumptionTrip_kWhPerKm", True), ("ConsumptionRolling_kWhPerKm", False)):
                ref = truth_rate(rel, whole) / 3600.0
                err = abs(v[name] - ref) / ref
                worst["consumption"] = max(worst["consumption"], err)
                if err > a.consumption_tol:
                    bad(f"{ts:.6f} {name} {v[name]:.3f}, truth {ref:.3f} kWh/km")
        if f.name == "Est_Range" and true_m >= 2000.0:
            ref = pack.usable_J(interp(truth_t, truth_soc, rel)) / truth_rate(rel, False) / 1000.0
            err = abs(v["RangeRemaining_km"] - ref) / ref
            late = true_m >= 5000.0
            worst["range" if late else "range_early"] = max(worst["range" if late else "range_early"], err)
            if err > (a.range_tol if late else a.range_tol_early):
                bad(f"{ts:.6f} RangeRemaining_km {v['RangeRemaining_km']:.1f}, recomputed from the truth {ref:.1f}")
            if not v["RangeLow_km"] <= v["RangeRemaining_km"] <= v["RangeHigh_km"]:
                bad(f"{ts:.6f} Est_Range band {v['RangeLow_km']} / {v['RangeHigh_km']} does not hold {v['RangeRemaining_km']}")
        if f.name == "Est_Status" and a.clean and ts - t_first > 5.0:
            core = 0x7F
            status_n += 1
            if a.stale_tol is not None and int(v["StaleSignalMask"]) & core and not (
                    (int(v["OutOfRangeSignalMask"]) | int(v["JumpSignalMask"])) & core):
                stale_n += 1
            elif (int(v["StaleSignalMask"]) | int(v["OutOfRangeSignalMask"]) | int(v["JumpSignalMask"])) & core:
                bad(f"{ts:.6f} Est_Status core fault masks {int(v['StaleSignalMask']):#x} "
                    f"{int(v['OutOfRangeSignalMask']):#x} {int(v['JumpSignalMask']):#x}")
            elif v["CurrentSource"] != 0:
                bad(f"{ts:.6f} CurrentSource {v['CurrentSource']:.0f}")
    span = t_last - t_first
    if a.clean and a.stale_tol is not None:
        print(f"Est_Status with a stale core input: {stale_n} of {status_n}")
        if stale_n > a.stale_tol * status_n:
            bad(f"{stale_n} of {status_n} Est_Status frames show a stale core input (at most {a.stale_tol:.0%})")
    for can_id, f in est.items():
        expected = span / (f.cycle_time / 1000.0)
        if a.timing_tol is not None:
            n, k = intervals.get(can_id, 0), off.get(can_id, 0)
            if k > 0.05 * n:
                bad(f"{f.name}: {k} of {n} intervals more than {a.timing_tol:.0%} off {f.cycle_time} ms")
            if abs(counts[can_id] - expected) > a.timing_tol * expected + 2:
                bad(f"{f.name}: {counts[can_id]} frames in {span:.2f} s, {expected:.0f} expected")
        elif abs(counts[can_id] - expected) > 2:
            bad(f"{f.name}: {counts[can_id]} frames in {span:.2f} s, {expected:.0f} expected")
    print(f"{a.out}: {len(frames)} frames, {span:.1f} s; worst: SoC {worst['soc_pp']:.3f} pp, net energy "
          f"{worst['energy_kWh']:.3f} kWh, distance {worst['distance_km']:.3f} km, interval "
          f"{worst['interval_ms']:.2f} ms off the cycle, consumption {100 * worst['consumption']:.1f} %, range "
          f"{100 * worst['range_early']:.1f} % (2-5 km) / {100 * worst['range']:.1f} % (from 5 km)")
    if a.timing_tol is not None:
        print("intervals beyond " + f"{a.timing_tol:.0%}: " + ", ".join(
            f"{f.name} {off.get(i, 0)}/{intervals.get(i, 0)} ({counts[i]} frames)" for i, f in est.items()))
    for m in fail:
        print("FAIL", m)
    return 1 if fail else 0


if __name__ == "__main__":
    sys.exit(main())
