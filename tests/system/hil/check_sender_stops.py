#!/usr/bin/python3
"""The checks of ecu_sender_stops_vcan.sh on the recorded bus (candump -L): BMS_BattCurrent
stops; its staleness is flagged within 4 cycle times; any other 10 ms input silent that long
(dropped frames) is flagged likewise; and nothing is flagged stale that the recorded input does
not justify (a silence of more than 3 cycle times). Times are the kernel's receive times of the recording
socket, the same clock the ECU ages its inputs by.

A frame is on the bus when its tick ends, up to the tick's run time after the tick's start
(busrange-ecu's max_tick_us, measured, given as the second argument): so every Est_Status
recorded 40 ms + that after the last BMS_BattCurrent frame must flag it.

With --no-stop (a run where no sender stops: clean, duplicated or reordered frames), the stop's
checks are left out and no fault may show that the recorded input does not justify: stale bits as
above; a CurrentSource other than measured only with the battery current flagged stale in the
same Est_Status; no range or jump mask, FaultTimeBackwards, FaultFramesLost (unless
KERNEL_DROPS, the ECU's count, is given and not 0), and no out-of-range, jump, time-backwards or
decode-error count in Est_FaultCounters, no NonFiniteCount in Est_Diag.

--max-age US (busrange-ecu's max_frame_age_us: the oldest a frame was when its tick took it):
a frame stamped on the bus can reach the ECU late (a stalled task, the guest kernel's receive
work deferred under load), so a stale flag is justified by a silence of more than 3 cycle times
minus that age (found on vcan at load 9: flags after 24 ms of silence, every frame there).

Usage: check_sender_stops.py BUS.log MAX_TICK_US [ID] [--max-age US]   (exit 0 pass, 1 fail, 2 bad
       command line; ID: an input whose dropped frames must have been flagged in an Est_Status)
       check_sender_stops.py --no-stop BUS.log MAX_TICK_US [KERNEL_DROPS] [--max-age US]
"""
import sys

EST_STATUS = "18FF2580"
EST_FAULT_COUNTERS = "18FF2680"
EST_DIAG = "18FF2880"
# The 10 ms inputs and their StaleSignalMask bits (firmware/app/outputs.cpp mask_bit).
INPUTS = {"0CFF10F3": (0, "battery current"), "0CFF11EF": (1, "motor inverter current"),
          "0CFF12E8": (2, "aux inverter current"), "0CFF13E9": (3, "battery voltage")}
CYCLE_S = 0.010
STALE_S = 3 * CYCLE_S          # signals.hpp kStaleCycles
FLAG_WITHIN_S = 4 * CYCLE_S    # issue 16: flagged stale within 4 cycle times
MARGIN_S = 0.001               # the recording's and the ECU's receive times


def main(path, max_tick_s, no_stop=False, kernel_drops=0, max_age_s=0.0, need=None):
    times = {i: [] for i in INPUTS}
    status = []  # (t, stale mask, current source)
    other = []   # --no-stop: faults no recorded input can justify
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) < 3 or "#" not in parts[2]:
                continue
            t = float(parts[0].strip("()"))
            cid, data = parts[2].split("#", 1)
            if cid in times:
                times[cid].append(t)
            elif cid == EST_STATUS and len(data) >= 4:
                b = bytes.fromhex(data)
                status.append((t, b[1], b[0] >> 4 & 3))
                if no_stop and (b[0] & 0x08 or b[4] or b[5] or (b[0] & 0x40 and not kernel_drops)):
                    other.append("Est_Status at %.3f: time-backwards %d, frames-lost %d, range mask 0x%02x, "
                                 "jump mask 0x%02x" % (t, b[0] >> 3 & 1, b[0] >> 6 & 1, b[4], b[5]))
            elif cid == EST_FAULT_COUNTERS and no_stop:
                b = bytes.fromhex(data)
                if b[1] or b[2] or b[3] or b[5]:
                    other.append("Est_FaultCounters at %.3f: out-of-range %d, jump %d, time-backwards %d, "
                                 "decode errors %d" % (t, b[1], b[2], b[3], b[5]))
            elif cid == EST_DIAG and no_stop:
                b = bytes.fromhex(data)
                if b[0]:
                    other.append("Est_Diag at %.3f: %d non-finite outputs caught" % (t, b[0]))
    battery = times["0CFF10F3"]
    if no_stop:  # nothing stops: the stop's checks see no Est_Status after it
        battery = battery + [float("inf")]
    if not battery or not status:
        print("FAIL: no BMS_BattCurrent or no Est_Status recorded")
        return 1
    first_in = min(v[0] for v in times.values() if v)
    last_in = max(v[-1] for v in times.values() if v)
    t_stop = battery[-1]
    fail = []

    def silent_in(ts, a, b):
        """The longest silence of a sender within [a, b] (from its last frame before b)."""
        prev = None
        longest = 0.0
        for t in ts:
            if t > b:
                break
            if prev is not None and t >= a:
                longest = max(longest, t - prev)
            prev = t
        if prev is None:
            return b - first_in
        return max(longest, b - prev)

    import bisect

    def must_flag(ts, t):
        """No frame within 4 cycle times and the longest tick before t: the tick that sent this
        Est_Status started at most max_tick_s before it, with the input older than 3 cycles."""
        a = t - max_tick_s - FLAG_WITHIN_S
        if a < first_in:
            return False
        i = bisect.bisect_left(ts, a)
        return i >= len(ts) or ts[i] > t

    gaps_flagged = {cid: 0 for cid in INPUTS}
    flagged_after = None
    checked = 0
    prev_t = None
    for t, mask, source in status:
        window_start = prev_t if prev_t is not None else t - 0.1
        prev_t = t
        if t < first_in + 0.5 or t > last_in:
            continue  # before the inputs start and after they end, silence is on purpose
        checked += 1
        if no_stop and source != 0 and not mask & 1:
            fail.append("Est_Status at %.3f s: CurrentSource %d with the battery current not stale"
                        % (t - first_in, source))
        if t >= t_stop + FLAG_WITHIN_S + max_tick_s:
            if not mask & 1 or source == 0:
                fail.append("Est_Status at %.3f s after the stop: battery current not flagged stale (mask 0x%02x, "
                            "source %d)" % (t - t_stop, mask, source))
            elif flagged_after is None:
                flagged_after = t - t_stop
        for cid, (bit, name) in INPUTS.items():
            if cid != "0CFF10F3" and must_flag(times[cid], t):
                if not mask & (1 << bit):
                    fail.append("Est_Status at %.3f s: %s silent for 4 cycle times and the longest tick, not flagged"
                                % (t - first_in, name))
                else:
                    gaps_flagged[cid] += 1
            if not mask & (1 << bit):
                continue
            if cid == "0CFF10F3" and t >= t_stop:
                continue  # flagged after its stop: right (checked above when it must be)
            if silent_in(times[cid], window_start, t) <= STALE_S - max_age_s - MARGIN_S:
                fail.append("Est_Status at %.3f s: %s flagged stale, its longest silence in the window %.1f ms "
                            "(the longest frame wait %.1f ms)"
                            % (t - first_in, name, 1000 * silent_in(times[cid], window_start, t), 1000 * max_age_s))
    fail += other
    if no_stop:
        print("recorded: %d BMS_BattCurrent frames; %d Est_Status checked; Est_Status that had to flag a silent "
              "input, flagged: %s" % (len(battery) - 1, checked, ", ".join(
                  "%s %d" % (INPUTS[c][1], n) for c, n in gaps_flagged.items())))
        for m in fail[:20]:
            print("FAIL " + m)
        return 1 if fail else 0
    print("recorded: %d BMS_BattCurrent frames, the last %.3f s after the first input; %d Est_Status checked; "
          "the first after the stop + 40 ms + the longest tick (%.1f ms) came %.1f ms after the stop, flagged"
          % (len(battery), t_stop - first_in, checked, 1000 * max_tick_s, 1000 * (flagged_after or -1)))
    print("Est_Status that had to flag a silent input, flagged: " +
          ", ".join("%s %d" % (INPUTS[c][1], n) for c, n in gaps_flagged.items() if c != "0CFF10F3"))
    if need:
        if gaps_flagged.get(need, 0) == 0:
            fail.append("the dropped frames of %s were not flagged in any Est_Status" % need)
    for m in fail[:20]:
        print("FAIL " + m)
    if len(fail) > 20:
        print("FAIL ... %d in all" % len(fail))
    if flagged_after is None:
        print("FAIL no Est_Status after the stop")
        return 1
    return 1 if fail else 0


if __name__ == "__main__":
    args = sys.argv[1:]
    if args and args[0] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0)
    max_age_s = 0.0
    if "--max-age" in args:
        k = args.index("--max-age")
        if k + 1 >= len(args):
            print("check_sender_stops: --max-age needs microseconds", file=sys.stderr)
            sys.exit(2)
        max_age_s = float(args[k + 1]) * 1e-6
        del args[k:k + 2]
    no_stop = bool(args) and args[0] == "--no-stop"
    if no_stop:
        args = args[1:]
    if len(args) < 2:
        print("usage: check_sender_stops.py [--no-stop] BUS.log MAX_TICK_US [ID | KERNEL_DROPS] [--max-age US]"
              "  (--help)", file=sys.stderr)
        sys.exit(2)
    if no_stop:
        sys.exit(main(args[0], float(args[1]) * 1e-6, True, int(args[2]) if len(args) > 2 else 0, max_age_s))
    sys.exit(main(args[0], float(args[1]) * 1e-6, max_age_s=max_age_s, need=args[2] if len(args) > 2 else None))
