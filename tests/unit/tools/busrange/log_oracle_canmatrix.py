#!/usr/bin/python3
"""Oracle: `busrange log to-csv` against canmatrix on a random log of every DBC message.

Writes a seeded random candump log (random payload bytes, so NA/error/out-of-range raws
occur), runs `busrange log to-csv`, and checks every cell against canmatrix's decode of
the same frame: numbers equal the physical value, NA/ERR/OOR tokens carry its raw value.
Usage: oracle_canmatrix.py BUSRANGE DBC WORKDIR
"""
import csv
import os
import random
import subprocess
import sys
from decimal import Decimal

import canmatrix.formats


def main():
    busrange, dbc, work = sys.argv[1:4]
    db = canmatrix.formats.loadp_flat(dbc)
    rng = random.Random(2024)
    log = os.path.join(work, "oracle.log")
    frames = []
    with open(log, "w") as out:
        for k in range(5000):
            f = rng.choice(db.frames)
            data = bytes(rng.getrandbits(8) for _ in range(f.size))
            out.write(f"(1700000000.{k:06d}) can0 {f.arbitration_id.id:08X}#{data.hex().upper()}\n")
            frames.append((f, data))
    csv_path = os.path.join(work, "oracle.csv")
    subprocess.run([busrange, "log", "to-csv", log, "-o", csv_path], check=True)

    checked = 0
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(frames), (len(rows), len(frames))
    for row, (frame, data) in zip(rows, frames):
        assert row["message"] == frame.name, (row["message"], frame.name)
        for name, sig in frame.decode(data).items():
            cell = row[f"{frame.name}.{name}"]
            if cell[:2] in ("NA", "ER", "OO"):
                # The raw is given unless it is the first of its J1939 range (0xFF00 / 0xFE00...).
                if ":" in cell:
                    assert int(cell.split(":")[1], 16) == sig.raw_value, (frame.name, name, cell, sig.raw_value)
                assert Decimal(sig.phys_value) > Decimal(sig.signal.max), (frame.name, name, cell, sig.phys_value)
            else:
                assert Decimal(cell) == Decimal(sig.phys_value), (frame.name, name, cell, sig.phys_value)
            checked += 1
    print(f"oracle: {checked} cells of {len(frames)} frames agree with canmatrix")
    return 0


if __name__ == "__main__":
    sys.exit(main())
