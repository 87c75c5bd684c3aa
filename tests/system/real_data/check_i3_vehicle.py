#!/usr/bin/env python3
"""The BMW i3 vehicle file loads and is plausible (docs/real-data.md, "Plausibility"):
`busrange vehicle check` accepts it and `busrange simulate` gives a car's consumption on
light-duty cycles (net at the battery, flat, no heating): UDDS and WLTC 3b within
0.09-0.16 kWh/km, US06 within 0.13-0.22 (the bus gives ~1.3 kWh/km). Needs no trip data.
Usage: check_i3_vehicle.py BUSRANGE SOURCE_DIR"""
import json
import os
import subprocess
import sys

BANDS = {"udds": (0.09, 0.16), "wltc_3b": (0.09, 0.16), "us06": (0.13, 0.22)}


def main(busrange, src):
    vehicle = os.path.join(src, "data", "vehicles", "bmw_i3_60ah.toml")
    r = subprocess.run([busrange, "vehicle", "check", vehicle], capture_output=True, text=True)
    if r.returncode != 0 or "ok" not in r.stdout:
        print(f"FAIL vehicle check: {r.stdout}{r.stderr}")
        return 1
    failures = 0
    for cycle, (lo, hi) in BANDS.items():
        r = subprocess.run([busrange, "simulate", "--cycle", os.path.join(src, "data", "cycles", "fastsim", cycle + ".csv"),
                            "--vehicle", vehicle, "--initial-soc", "0.8", "--no-trace", "--json"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            print(f"FAIL simulate {cycle}: {r.stderr}")
            failures += 1
            continue
        net = json.loads(r.stdout)["net_kWh_per_km"]
        ok = lo <= net <= hi
        failures += not ok
        print(f"{'ok  ' if ok else 'FAIL'} {cycle}: {net:.3f} kWh/km (band {lo}-{hi})")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
