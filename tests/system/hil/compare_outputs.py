#!/usr/bin/python3
"""Real time against virtual time (issue 16): the Est_* frames busrange-ecu sent on vcan0 while
canplayer played an excerpt at its own pace, against the Est_* frames of busrange-ecu --replay of
the same excerpt in virtual time (the reference). Only what load cannot break is asserted; the
timing itself is measured and printed (docs/figures.md).

Inputs
  --dbc DBC         the CAN database (parsed here, python3 stdlib only: no generated code)
  --real BUS.log    candump -L of vcan0 in the real-time run: the input frames and the Est_*
                    frames (ids 0x18FF2n80), kernel receive times
  --excerpt LOG     the excerpt canplayer played (log times), frame for frame the inputs in BUS.log
  --virtual OUT.log busrange-ecu --replay --out of the reference excerpt (log times)
  --reference LOG   the excerpt the reference was replayed from, when not --excerpt (a perturbed
                    excerpt played against the clean reference: duplicated or reordered frames)

Time: the real run's log time is its receive time minus the epoch (the first input's receive time
minus its log time). The reference replay starts its ticks at the real run's first tick (the host
script puts a marker frame there), so both tick at the same phase.

Checks
  frames   (real run) every Est_* frame of 8 bytes, Checksum = CRC-8 SAE J1850 over the 29-bit id
           (big-endian) and bytes 0..6, AliveCounter +1 mod 16 per message, every signal finite and
           in its DBC [min|max], no J1939 NotAvailable/Error raw (16-bit signals >= 0xFB00) once the
           SoC is known, RouteCanComplete NotAvailable allowed (no route profile); Est_Diag
           NonFiniteCount 0 (the encoder writes a NaN as 0 and saturates a value at its DBC range,
           so the wire alone cannot show either: the estimator's sanitize counts what it caught)
  window   the common interval: from --skip seconds (default 0.5) after the first input to the last
           input, in log time
  order    the message ids in the window in the same order as the reference's: the fewest deletions
           and insertions that turn the one sequence into the other touch at most one frame of each
           id (a swap costs two, so it fails); the reference's window is wider by the outputs'
           worst offset and its frames beyond the real run's first and last are free
  counts   per id, the window's frame count within +-1 of the reference's aligned span
  values   each real frame against the reference frame of its id nearest in log time: every
           compared signal within max|d/dt| x T + 1 LSB, max|d/dt| per signal from the reference's
           own frames (consecutive frames), T the measured timing offset: the inputs' worst
           lateness (receive time against the excerpt's log time, after the epoch) + the outputs'
           worst offset (real against matched reference frame) + one tick (10 ms, the wait for the
           next tick in either run). Not compared by value: AliveCounter, Checksum, and the fault
           flags, masks and counters (Est_Status, Est_FaultCounters, Est_Diag's counters): a
           stall makes an input really stale; check_sender_stops.py checks those against the
           recorded input instead. Nor Est_Soc.PredictedBattCurrent_A (TIMING_SENSITIVE below).
  --frames-only    only the frame checks (no reference: the flood run); with --lost N (the ECU's
           kernel drops + its own drops over the tick budget) also: when N > 0, FaultFramesLost in
           at least one Est_Status, and the last Est_Diag's FramesLostCount = N (saturating at 64255)
  --self-test      builds a real-time bus from --virtual and --excerpt (the reference moved to an
           epoch, the inputs shifted), checks that it passes, then that each of these perturbations
           fails: a SocMeasured 1 pp off, the outputs lagging 2 s behind their times, two frames
           swapped, two Est_Energy frames missing, a bad checksum, a value outside its DBC range
           (exit 0 when all behave)

Exit 0 pass, 1 a check failed, 2 bad command line or unreadable input.
"""
import argparse
import bisect
import gzip
import math
import re
import sys

TICK_S = 0.010
EST_ID_RE = re.compile(r"^18FF2[0-9A-F]80$")
# Compared by value: the estimates and what does not move. The fault group is load's.
NOT_BY_VALUE = {"AliveCounter", "Checksum"}
FAULT_MESSAGES = {"Est_Status", "Est_FaultCounters"}
FAULT_SIGNALS = {"NonFiniteCount", "SpeedGapsBridged", "SpeedGapsFlagged", "FramesLostCount"}
# The model's current follows the acceleration, which the speed tracker takes from the samples'
# tick intervals, not their timestamps: the burst of speed frames after a stall of the player
# changes it (79 A off for one Est_Soc at load 8). Known, not fixed (the training set's extractor
# computes it the same way); the SoC model that integrates it is compared.
TIMING_SENSITIVE = {"PredictedBattCurrent_A"}


class Signal:
    def __init__(self, name, start, size, factor, offset, lo, hi):
        self.name, self.start, self.size = name, start, size
        self.factor, self.offset, self.lo, self.hi = factor, offset, lo, hi

    def raw(self, word):
        return (word >> self.start) & ((1 << self.size) - 1)

    def phys(self, raw):
        return raw * self.factor + self.offset


class Message:
    def __init__(self, can_id, name, length):
        self.id, self.name, self.length, self.signals, self.cycle_ms = can_id, name, length, [], None


def read_dbc(path):
    """The Est_* messages of a DBC: BO_, SG_ (little-endian unsigned, as this DBC has only) and
    GenMsgCycleTime."""
    msgs, cur = {}, None
    bo = re.compile(r"^BO_ (\d+) (\w+)\s*: (\d+) ")
    sg = re.compile(r"^\s+SG_ (\w+) : (\d+)\|(\d+)@([01])([+-]) \(([^,]+),([^)]+)\) \[([^|]+)\|([^\]]+)\]")
    cyc = re.compile(r'^BA_ "GenMsgCycleTime" BO_ (\d+) (\d+);')
    with open(path) as f:
        for line in f:
            m = bo.match(line)
            if m:
                can_id = int(m.group(1)) & 0x1FFFFFFF
                cur = Message(can_id, m.group(2), int(m.group(3))) if m.group(2).startswith("Est_") else None
                if cur:
                    msgs[can_id] = cur
                continue
            m = sg.match(line)
            if m and cur is not None:
                if m.group(4) != "1" or m.group(5) != "+":
                    raise ValueError("%s.%s: only little-endian unsigned signals are read" % (cur.name, m.group(1)))
                cur.signals.append(Signal(m.group(1), int(m.group(2)), int(m.group(3)), float(m.group(6)),
                                          float(m.group(7)), float(m.group(8)), float(m.group(9))))
                continue
            m = cyc.match(line)
            if m and int(m.group(1)) & 0x1FFFFFFF in msgs:
                msgs[int(m.group(1)) & 0x1FFFFFFF].cycle_ms = int(m.group(2))
    return msgs


def read_log(path):
    """candump -L lines as (time, id text, data bytes)."""
    opener = gzip.open if path.endswith(".gz") else open
    out = []
    with opener(path, "rt") as f:
        for n, line in enumerate(f, 1):
            parts = line.split()
            if len(parts) < 3 or "#" not in parts[2]:
                raise ValueError("%s:%d: not a candump -L line" % (path, n))
            cid, data = parts[2].split("#", 1)
            out.append((float(parts[0].strip("()")), cid.upper(), bytes.fromhex(data) if data[:1] != "R" else b""))
    return out


def crc8_j1850(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def decode(msg, data):
    word = int.from_bytes(data, "little")
    return {s.name: (s.raw(word), s.phys(s.raw(word))) for s in msg.signals}


def check_frames(msgs, est, fail):
    """est: [(t, id, data)] of one run. Frame-level checks; returns the count checked."""
    last_alive = {}
    soc_known = False
    for t, cid, data in est:
        m = msgs.get(cid)
        if m is None:
            fail.append("%.6f: id %08X is not an Est_* message of the DBC" % (t, cid))
            continue
        if len(data) != m.length:
            fail.append("%.6f %s: length %d" % (t, m.name, len(data)))
            continue
        if data[-1] != crc8_j1850(cid.to_bytes(4, "big") + data[:-1]):
            fail.append("%.6f %s: checksum %02X" % (t, m.name, data[-1]))
        v = decode(m, data)
        alive = v["AliveCounter"][0]
        if cid in last_alive and alive != (last_alive[cid] + 1) % 16:
            fail.append("%.6f %s: AliveCounter %d after %d" % (t, m.name, alive, last_alive[cid]))
        last_alive[cid] = alive
        if m.name == "Est_Soc" and v["SocMeasured_pct"][0] < 0xFB00:
            soc_known = True
        if m.name == "Est_Diag" and v["NonFiniteCount"][0]:
            # On the wire a NaN is encoded as 0 and a value beyond the DBC range saturates at it:
            # sanitize's count is what shows a non-finite output.
            fail.append("%.6f Est_Diag: %d non-finite outputs caught" % (t, v["NonFiniteCount"][0]))
        for s in m.signals:
            raw, phys = v[s.name]
            if s.name == "RouteCanComplete" and raw == 3:
                continue  # NotAvailable: no route profile
            if s.size == 16 and raw >= 0xFB00 and s.name != "TickOverrunCount":
                if not soc_known:
                    continue  # before the first voltage: SoC and range NotAvailable on purpose
                fail.append("%.6f %s.%s: raw %#x is NotAvailable/Error" % (t, m.name, s.name, raw))
                continue
            if not math.isfinite(phys) or phys < s.lo - 1e-9 or phys > s.hi + 1e-9:
                fail.append("%.6f %s.%s = %g outside [%g|%g]" % (t, m.name, s.name, phys, s.lo, s.hi))
    return len(est)


MAX_EDITS = 24  # the band of the alignment: far more than +-1 frame of each of the 9 messages


def indel_edits(a, b):
    """The fewest deletions and insertions that turn the reference sequence a into b, per element
    (a dict), with a's frames before b's first and after b's last free (the reference's window is
    the wider: real frames are up to the output offset off their reference), and the span of a
    aligned (i0, i1); None beyond MAX_EDITS. Banded dynamic programming (|i - j| <= MAX_EDITS):
    difflib's matcher aligns periodic sequences such as these badly (a swap can cost it hundreds)."""
    n, m, k = len(a), len(b), MAX_EDITS
    inf = float("inf")
    cost = [dict() for _ in range(n + 1)]  # cost[i][j]: edits to turn a[i0:i] into b[:j]
    for i in range(n + 1):
        for j in range(max(0, i - k), min(m, i + k) + 1):
            if j == 0:
                cost[i][j] = 0  # a's leading frames: free
                continue
            best = cost[i - 1].get(j - 1, inf) if i > 0 and a[i - 1] == b[j - 1] else inf
            if i > 0:
                best = min(best, cost[i - 1].get(j, inf) + 1)
            best = min(best, cost[i].get(j - 1, inf) + 1)
            cost[i][j] = best
    ends = [(cost[i][m], i) for i in range(n + 1) if m in cost[i]]  # a's trailing frames: free
    if not ends or min(ends)[0] > k:
        return None
    _, i1 = min(ends)
    edits, i, j = {}, i1, m
    while j > 0:
        if i > 0 and a[i - 1] == b[j - 1] and cost[i][j] == cost[i - 1].get(j - 1):
            i, j = i - 1, j - 1
        elif i > 0 and cost[i][j] == cost[i - 1].get(j, inf) + 1:
            edits[a[i - 1]] = edits.get(a[i - 1], 0) + 1
            i -= 1
        else:
            edits[b[j - 1]] = edits.get(b[j - 1], 0) + 1
            j -= 1
    return edits, (i, i1)


def compared(msg, s):
    return (s.name not in NOT_BY_VALUE and msg.name not in FAULT_MESSAGES and s.name not in FAULT_SIGNALS
            and s.name not in TIMING_SENSITIVE)


def compare(msgs, real_bus, excerpt, virtual, skip_s=0.5, fail=None, quiet=False):
    """real_bus: [(t, id text, data)] the recorded bus; excerpt: the played log; virtual: the
    reference's Est_* frames. Appends failures to `fail`, returns the measured figures."""
    fail = [] if fail is None else fail
    inputs = [(t, c, d) for t, c, d in real_bus if not EST_ID_RE.match(c)]
    real = [(t, int(c, 16), d) for t, c, d in real_bus if EST_ID_RE.match(c)]
    ref = [(t, int(c, 16), d) for t, c, d in virtual]
    if not inputs or not excerpt or not real or not ref:
        fail.append("empty run: %d inputs recorded, %d in the excerpt, %d Est_* real, %d reference"
                    % (len(inputs), len(excerpt), len(real), len(ref)))
        return {}
    check_frames(msgs, real, fail)
    # Inputs: frame for frame the excerpt (canplayer plays it in order; the host script checks the
    # count). Their lateness after the epoch is the input side of the timing offset.
    epoch = inputs[0][0] - excerpt[0][0]
    if len(inputs) != len(excerpt):
        fail.append("%d input frames recorded, %d in the excerpt" % (len(inputs), len(excerpt)))
    late = [ti - epoch - te for (ti, ci, di), (te, ce, de) in zip(inputs, excerpt)]
    mismatched = sum(1 for (ti, ci, di), (te, ce, de) in zip(inputs, excerpt) if ci != ce or di != de)
    if mismatched:
        fail.append("%d recorded input frames differ from the excerpt's" % mismatched)
    in_offset = max(abs(x) for x in late)
    a, b = excerpt[0][0] + skip_s, inputs[-1][0] - epoch
    win_real = [(t - epoch, c, d) for t, c, d in real if a <= t - epoch <= b]
    # Values: the reference's max |d/dt| per signal, the matched frames' offsets.
    by_id = {}
    for t, c, d in ref:
        by_id.setdefault(c, []).append((t, decode(msgs[c], d)))
    slope = {}
    for c, frames in by_id.items():
        for (t0, v0), (t1, v1) in zip(frames, frames[1:]):
            if t1 <= t0:
                continue
            for s in msgs[c].signals:
                if v0[s.name][0] >= 0xFB00 and s.size == 16 or v1[s.name][0] >= 0xFB00 and s.size == 16:
                    continue  # NotAvailable: no slope
                k = (c, s.name)
                slope[k] = max(slope.get(k, 0.0), abs(v1[s.name][1] - v0[s.name][1]) / (t1 - t0))
    pairs, out_offset = [], 0.0
    for t, c, d in win_real:
        frames = by_id.get(c)
        if not frames:
            continue
        times = [x[0] for x in frames]
        i = bisect.bisect_left(times, t)
        j = min((k for k in (i - 1, i) if 0 <= k < len(frames)), key=lambda k: abs(frames[k][0] - t))
        out_offset = max(out_offset, abs(frames[j][0] - t))
        pairs.append((t, c, decode(msgs[c], d), frames[j][1]))
    # Order and counts: the reference's window wider by the output offset, its ends free.
    margin = out_offset + TICK_S
    win_ref = [(t, c, d) for t, c, d in ref if a - margin <= t <= b + margin]
    seq_r, seq_v = [c for _, c, _ in win_real], [c for _, c, _ in win_ref]
    aligned = indel_edits(seq_v, seq_r)
    if aligned is None:
        fail.append("order: more than %d frames deleted or inserted to match the reference's order" % MAX_EDITS)
        edits, (i0, i1) = {}, (0, len(seq_v))
    else:
        edits, (i0, i1) = aligned
    for c, n in sorted(edits.items()):
        if n > 1:
            fail.append("order: %s's frames need %d edits (deleted or inserted) to match the reference's order"
                        % (msgs[c].name if c in msgs else "%08X" % c, n))
    counts = {}
    for c in msgs:
        nr, nv = seq_r.count(c), seq_v[i0:i1].count(c)
        counts[c] = (nr, nv)
        if abs(nr - nv) > 1:
            fail.append("count: %s %d frames in the window, the reference %d" % (msgs[c].name, nr, nv))
    offset = in_offset + out_offset + TICK_S
    worst = {}
    for t, c, vr, vv in pairs:
        m = msgs[c]
        for s in m.signals:
            if not compared(m, s):
                continue
            (rr, pr), (rv, pv) = vr[s.name], vv[s.name]
            na_r, na_v = s.size == 16 and rr >= 0xFB00, s.size == 16 and rv >= 0xFB00
            if na_r or na_v:
                if rr != rv:
                    fail.append("%.3f %s.%s: raw %#x, the reference %#x" % (t, m.name, s.name, rr, rv))
                continue
            tol = slope.get((c, s.name), 0.0) * offset + s.factor + 1e-9
            err = abs(pr - pv)
            k = (m.name, s.name)
            if k not in worst or err / tol > worst[k][0] / worst[k][1]:
                worst[k] = (err, tol)
            if err > tol:
                fail.append("%.3f %s.%s = %g, the reference %g: off by %g, allowed %g (|d/dt| %g x %.1f ms + 1 LSB)"
                            % (t, m.name, s.name, pr, pv, err, tol, slope.get((c, s.name), 0.0), 1e3 * offset, ))
    figures = {"epoch": epoch, "in_offset_s": in_offset, "out_offset_s": out_offset, "offset_s": offset,
               "window": (a, b), "frames": len(win_real), "counts": counts, "worst": worst}
    if not quiet:
        print("window %.2f s (log time %.3f .. %.3f): %d Est_* frames real, %d reference aligned; timing offset "
              "%.1f ms = inputs' worst lateness %.1f ms + outputs' worst offset %.1f ms + one tick"
              % (b - a, a, b, len(win_real), i1 - i0, 1e3 * offset, 1e3 * in_offset, 1e3 * out_offset))
        print("counts (real/reference): " + ", ".join("%s %d/%d" % (msgs[c].name, *counts[c]) for c in msgs))
        top = sorted(worst.items(), key=lambda kv: -kv[1][0] / kv[1][1])[:6]
        print("closest to the tolerance: " + ", ".join("%s.%s %.4g of %.4g" % (k[0], k[1], e, tl)
                                                      for k, (e, tl) in top))
    return figures


def check_lost(msgs, est, lost, fail):
    """Lost frames flagged (Est_Status FaultFramesLost) and counted (Est_Diag FramesLostCount)."""
    by_name = {m.name: m for m in msgs.values()}
    status, diag = by_name["Est_Status"], by_name["Est_Diag"]
    flagged = sum(1 for t, c, d in est if c == status.id and decode(status, d)["FaultFramesLost"][0])
    counts = [decode(diag, d)["FramesLostCount"][0] for t, c, d in est if c == diag.id]
    last = counts[-1] if counts else None
    print("lost frames: %d (the ECU's count); flagged in %d Est_Status, the last Est_Diag counts %s"
          % (lost, flagged, last))
    if lost > 0 and flagged == 0:
        fail.append("%d frames lost and no Est_Status flags FaultFramesLost" % lost)
    if lost == 0 and flagged:
        fail.append("no frame lost and %d Est_Status flag FaultFramesLost" % flagged)
    if last != min(lost, 64255):
        fail.append("the last Est_Diag counts %s lost frames, not %d" % (last, min(lost, 64255)))


def periods(msgs, est):
    """Each message's intervals: (count, mean, min, max) in seconds."""
    last, out = {}, {}
    for t, c, _ in est:
        if c in last:
            out.setdefault(c, []).append(t - last[c])
        last[c] = t
    return {c: (len(v), sum(v) / len(v), min(v), max(v)) for c, v in out.items()}


def self_test(msgs, excerpt, virtual):
    """The comparer on a bus built from the reference itself, then perturbed: each must fail."""
    epoch = 1.8e9 - excerpt[0][0]
    delay = 0.0013  # every input 1.3 ms late, as a real bus

    def bus(est):
        b = [(t + epoch + delay, c, d) for t, c, d in excerpt]
        b += [(t + epoch, c, d) for t, c, d in est]
        return sorted(b, key=lambda x: x[0])

    def with_frame(est, i, data):
        e = list(est)
        e[i] = (e[i][0], e[i][1], data)
        return e

    def resign(cid, data):  # a frame with its checksum made right again
        return data[:-1] + bytes([crc8_j1850(int(cid, 16).to_bytes(4, "big") + data[:-1])])

    soc = msgs[next(c for c, m in msgs.items() if m.name == "Est_Soc")]
    mid = len(virtual) // 2
    i_soc = next(i for i in range(mid, len(virtual)) if int(virtual[i][1], 16) == soc.id)
    w = int.from_bytes(virtual[i_soc][2], "little") + 400  # + 400 LSB: SocMeasured 1 pp higher
    soc_off = with_frame(virtual, i_soc, resign(virtual[i_soc][1], w.to_bytes(8, "little")))
    def renumber(est):  # alive counters +1 again, checksums right: only the check under test fails
        out, alive = [], {}
        for t, c, d in est:
            sig = next(x for x in msgs[int(c, 16)].signals if x.name == "AliveCounter")
            word = int.from_bytes(d, "little")
            n = (alive[c] + 1) % 16 if c in alive else word >> sig.start & 0xF
            alive[c] = n
            word = word & ~(0xF << sig.start) | n << sig.start
            out.append((t, c, resign(c, word.to_bytes(8, "little"))))
        return out

    # Lagging outputs: from the middle on, each frame carries its id's data of 2 s earlier.
    lag, hist = [], {}
    for i, (t, c, d) in enumerate(virtual):
        hist.setdefault(c, []).append((t, d))
        old = [x for x in hist[c] if x[0] <= t - 2.0]
        lag.append((t, c, old[-1][1] if old and i >= mid else d))
    renum = renumber(lag)
    swapped = list(virtual)
    k = next(i for i in range(mid, len(virtual) - 1) if virtual[i][1] != virtual[i + 1][1])
    swapped[k], swapped[k + 1] = (swapped[k][0], swapped[k + 1][1], swapped[k + 1][2]), (
        swapped[k + 1][0], swapped[k][1], swapped[k][2])
    swapped = renumber(swapped)
    energy = next(c for c, m in msgs.items() if m.name == "Est_Energy")
    idx = [i for i in range(mid, len(virtual)) if int(virtual[i][1], 16) == energy][:2]
    missing = renumber([f for i, f in enumerate(virtual) if i not in idx])
    bad_crc = with_frame(virtual, i_soc, virtual[i_soc][2][:-1] + bytes([virtual[i_soc][2][-1] ^ 1]))
    w = int.from_bytes(virtual[i_soc][2], "little") & ~0xFFFF | 0xFAFF  # SocMeasured raw 0xFAFF: 160.6 %
    out_of_range = with_frame(virtual, i_soc, resign(virtual[i_soc][1], w.to_bytes(8, "little")))
    cases = [("the reference itself", virtual, True), ("SocMeasured 1 pp off", soc_off, False),
             ("the outputs 2 s late", renum, False), ("two frames swapped", swapped, False),
             ("two Est_Energy frames missing", missing, False), ("a bad checksum", bad_crc, False),
             ("SocMeasured out of its DBC range", out_of_range, False)]
    ok = True
    ref = [(t, c, d) for t, c, d in virtual]
    for name, est, should_pass in cases:
        fail = []
        compare(msgs, bus(est), excerpt, ref, fail=fail, quiet=True)
        passed = not fail
        good = passed == should_pass
        ok &= good
        print("self-test: %s: %s (%s)%s" % (name, "passes" if passed else "fails", "right" if good else "WRONG",
                                            "" if passed else ": " + fail[0]))
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--real", help="candump -L of the real-time run (inputs and Est_*)")
    ap.add_argument("--excerpt", help="the log canplayer played")
    ap.add_argument("--virtual", help="busrange-ecu --replay --out of the reference")
    ap.add_argument("--skip", type=float, default=0.5, help="seconds after the first input before the window")
    ap.add_argument("--frames-only", action="store_true", help="only the frame checks of --real's Est_* frames")
    ap.add_argument("--lost", type=int, default=None, help="with --frames-only: the frames the ECU says it lost")
    ap.add_argument("--periods", action="store_true", help="print each Est_* message's period in --real")
    ap.add_argument("--self-test", action="store_true", help="perturb the reference and watch each check fail")
    try:
        a = ap.parse_args()
    except SystemExit as e:
        sys.exit(0 if e.code == 0 else 2)
    try:
        msgs = read_dbc(a.dbc)
        if a.self_test:
            if not a.virtual or not a.excerpt:
                ap.error("--self-test needs --virtual and --excerpt")
            virtual = [f for f in read_log(a.virtual) if EST_ID_RE.match(f[1])]
            return self_test(msgs, [f for f in read_log(a.excerpt) if not EST_ID_RE.match(f[1])], virtual)
        if not a.real:
            ap.error("--real is needed")
        real = read_log(a.real)
        fail = []
        if a.frames_only:
            est = [(t, int(c, 16), d) for t, c, d in real if EST_ID_RE.match(c)]
            n = check_frames(msgs, est, fail)
            print("%d Est_* frames checked (checksum, alive counter, DBC ranges)" % n)
            if n == 0:
                fail.append("no Est_* frame recorded")
            if a.lost is not None:
                check_lost(msgs, est, a.lost, fail)
        else:
            if not a.excerpt or not a.virtual:
                ap.error("--excerpt and --virtual are needed (or --frames-only)")
            compare(msgs, real, read_log(a.excerpt), [f for f in read_log(a.virtual) if EST_ID_RE.match(f[1])],
                    skip_s=a.skip, fail=fail)
        if a.periods:
            est = [(t, int(c, 16), d) for t, c, d in real if EST_ID_RE.match(c)]
            for c, (n, mean, lo, hi) in sorted(periods(msgs, est).items()):
                m = msgs[c]
                print("period %s: %d intervals, mean %.2f ms, min %.2f, max %.2f ms, cycle %d ms, max error %.1f ms"
                      % (m.name, n, 1e3 * mean, 1e3 * lo, 1e3 * hi, m.cycle_ms,
                         1e3 * max(abs(lo - m.cycle_ms / 1e3), abs(hi - m.cycle_ms / 1e3))))
    except (OSError, ValueError) as e:
        print("compare_outputs: %s" % e, file=sys.stderr)
        return 2
    for m in fail[:20]:
        print("FAIL " + m)
    if len(fail) > 20:
        print("FAIL ... %d in all" % len(fail))
    return 1 if fail else 0


if __name__ == "__main__":
    sys.exit(main())
