#!/usr/bin/python3
"""Python peer of bench_log_decode: python-can's candump reader + canmatrix decoding.

Reads LOG with can.LogReader (can.io.CanutilsLogReader for .log), decodes every frame
with canmatrix through DBC, and prints one JSON object (frames, seconds, frames_per_s).
Needs the Debian python3 (/usr/bin/python3) with python3-can and python3-canmatrix.
"""
import argparse
import json
import sys
import time

import can
import canmatrix.formats


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("log")
    parser.add_argument("dbc")
    parser.add_argument("--limit", type=int, default=0, help="stop after this many frames (0: all)")
    args = parser.parse_args()

    db = canmatrix.formats.loadp_flat(args.dbc)
    # Look-up by (id, extended) once, as a careful script would; canmatrix's frame_by_id
    # searches the list on every call.
    frames_by_id = {(f.arbitration_id.id, f.arbitration_id.extended): f for f in db.frames}

    start = time.perf_counter()
    count = decoded = 0
    total = 0.0
    for msg in can.LogReader(args.log):
        count += 1
        frame = frames_by_id.get((msg.arbitration_id, msg.is_extended_id))
        if frame is not None and len(msg.data) == frame.size:
            signals = frame.decode(bytes(msg.data))
            total += float(next(iter(signals.values())).phys_value)
            decoded += 1
        if args.limit and count >= args.limit:
            break
    seconds = time.perf_counter() - start
    if decoded != count:
        print(f"only {decoded} of {count} frames decoded", file=sys.stderr)
        return 1
    print(json.dumps({"frames": count, "seconds": seconds, "frames_per_s": count / seconds}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
