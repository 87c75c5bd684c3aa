#!/usr/bin/python3
"""Writes a copy of an output log with Est_* signals scaled (as physical values), frames re-packed with their
AliveCounter and a recomputed CRC-8: the checker's self-test (golden_test.sh) that a wrong
range or consumption is caught by the physics checks, not by the checksum.

Usage: scale_outputs.py DBC IN.log[.gz] OUT.log MESSAGE SIGNAL[,SIGNAL...] FACTOR
"""
import gzip
import sys

import canmatrix.formats

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from check_outputs import crc8_j1850  # noqa: E402


def main(dbc, src, dst, message, signals, factor):
    db = canmatrix.formats.loadp_flat(dbc)
    frame = next(f for f in db.frames if f.name == message)
    wanted = [s for s in frame.signals if s.name in signals.split(",")]
    opener = gzip.open if src.endswith(".gz") else open
    with opener(src, "rt") as fin, open(dst, "w") as fout:
        for line in fin:
            ts, iface, body = line.split()
            can_id, data = body.split("#")
            if int(can_id, 16) == frame.arbitration_id.id:
                word = int.from_bytes(bytes.fromhex(data), "little")
                for s in wanted:
                    mask = (1 << s.size) - 1
                    raw = (word >> s.start_bit) & mask
                    phys = raw * float(s.factor) + float(s.offset)  # scaled as a physical value
                    raw = int(round((phys * float(factor) - float(s.offset)) / float(s.factor)))
                    raw = max(0, min(mask - 0x500 if s.size == 16 else mask, raw))  # below J1939's reserved raws
                    word = (word & ~(mask << s.start_bit)) | (raw << s.start_bit)
                b = bytearray(word.to_bytes(8, "little"))
                b[7] = crc8_j1850(int(can_id, 16).to_bytes(4, "big") + bytes(b[:7]))
                data = b.hex().upper()
            fout.write(f"{ts} {iface} {can_id}#{data}\n")


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
