#!/usr/bin/python3
"""Oracle: decode the payloads written by dbc_oracle_dump with canmatrix and compare.

Usage: oracle_canmatrix.py DUMP_EXE FIXTURE_DIR BUS_DBC_DIR. Run with the Debian python3
(python3-canmatrix). Raw values must agree exactly, physical values to a millionth of the
signal's resolution (float32 signals: to float precision), and a multiplexed signal must be
present in both decodes or in neither.
"""

import math
import os
import subprocess
import sys
import tempfile

import canmatrix
import canmatrix.formats

FILES = {
    "busrange": "busrange.dbc",
    "features": "features.dbc",
    "gm_global_a_high_voltage_management": "gm_global_a_high_voltage_management.dbc",
    "gm_global_a_powertrain": "gm_global_a_powertrain.dbc",
    "tesla_can": "tesla_can.dbc",
    "tesla_model3_party": "tesla_model3_party.dbc",
    "Model3CAN": "Model3CAN.dbc",
}


def load(path):
    dbs = canmatrix.formats.loadp(path)
    return next(iter(dbs.values()))


def long_names(dbc_path):
    """canmatrix renames a signal to its "SystemSignalLongSymbol" attribute (Model3CAN.dbc
    has 80); the generated code keeps the SG_ name, which is what the DBC standard defines."""
    names = {}
    with open(dbc_path, encoding="latin-1") as f:
        for line in f:
            parts = line.split()
            if len(parts) == 6 and parts[0] == "BA_" and parts[1] == '"SystemSignalLongSymbol"':
                names[(int(parts[3]), parts[4])] = parts[5].strip('";')
    return names


def check(name, dbc_path, dump_path):
    db = load(dbc_path)
    renamed = long_names(dbc_path)
    frames = signals = failures = 0
    with open(dump_path) as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        _, id_hex, ext, data_hex = lines[i].split(" ")
        i += 1
        ours = []
        while i < len(lines) and lines[i].startswith("S "):
            _, sig, present, raw_hex, phys = lines[i].split(" ")
            ours.append((sig, present == "1", int(raw_hex, 16), float(phys)))
            i += 1
        frame = db.frame_by_id(canmatrix.ArbitrationId(int(id_hex, 16), extended=ext == "1"))
        if frame is None:
            print(f"{name}: canmatrix has no frame 0x{id_hex}")
            failures += 1
            continue
        frames += 1
        raw_id = int(id_hex, 16) | (0x80000000 if ext == "1" else 0)
        ours = [(renamed.get((raw_id, sig), sig), present, raw, phys)
                for sig, present, raw, phys in ours]
        # Signals beyond the DLC were left out by the generator (--lenient, with a warning);
        # canmatrix keeps them and then fails to decode the frame, so drop them here too.
        kept = {sig for sig, _, _, _ in ours}
        frame.signals = [s for s in frame.signals if s.name in kept]
        theirs = frame.decode(bytearray.fromhex(data_hex))
        for sig, present, raw, phys in ours:
            signals += 1
            s = frame.signal_by_name(sig)
            if (sig in theirs) != present:
                failures += 1
                if failures < 20:
                    print(f"{name}: {frame.name}.{sig} data {data_hex}: present ours {present}, "
                          f"canmatrix {sig in theirs}")
                continue
            if not present:
                continue
            value = theirs[sig]
            their_phys = float(value.phys_value)
            if s.is_float:
                ok = (math.isnan(phys) and math.isnan(their_phys)) or phys == their_phys or \
                    abs(phys - their_phys) <= 1e-6 * abs(their_phys)
            else:
                their_raw = int(value.raw_value) & ((1 << s.size) - 1)
                tol = abs(float(s.factor)) * 1e-6 + 1e-12 * abs(their_phys)
                if name == "busrange":
                    # float physical type: raw * factor and + offset each round to half an
                    # ulp of their magnitude, and the float factor itself is rounded.
                    tol += (abs(their_raw * float(s.factor)) + abs(float(s.offset))) * 2.0 ** -22
                ok = their_raw == raw and abs(phys - their_phys) <= tol
            if not ok:
                failures += 1
                if failures < 20:
                    print(f"{name}: {frame.name}.{sig} data {data_hex}: ours raw {raw:X} phys "
                          f"{phys!r}, canmatrix raw {value.raw_value} phys {value.phys_value}")
    print(f"{name}: {len(db.frames)} messages, {frames} frames, {signals} signal values, "
          f"{failures} disagreements")
    return failures == 0 and frames > 0


def main():
    exe, fixtures, bus_dir = sys.argv[1:4]
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([exe, out], check=True)
        ok = True
        for name, file in FILES.items():
            folder = bus_dir if name == "busrange" else fixtures
            ok &= check(name, os.path.join(folder, file), os.path.join(out, name + ".txt"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
