#!/usr/bin/env python3
"""DBC files for the bad-input suite's dbcgen cases (cases.txt): make_dbc.py KIND > FILE.

Each KIND is a small DBC (or a large one, for the limits) that dbcgen must refuse with
file:line and exit 3, or accept (exit 0). Lines 1-4 are the header; the first BO_ is line 5
and its first SG_ line 6.
"""
import sys

HEAD = 'VERSION ""\nNS_ :\nBS_:\nBU_: A\n'


def msg(signals, name="M", frame_id=1):
    return f"BO_ {frame_id} {name}: 8 A\n" + "".join(f" SG_ {s} A\n" for s in signals)


def sig(name, layout, scaling="(1,0)", mux=""):
    return f'{name} {mux + " " if mux else ""}: {layout} {scaling} [0|0] ""'


KINDS = {
    # signals that can be in the same frame and share bits, in either byte order
    "overlap_intel": HEAD + msg([sig("S", "0|8@1+"), sig("T", "4|8@1+")]),
    "overlap_motorola": HEAD + msg([sig("S", "7|8@0+"), sig("T", "0|8@0+")]),
    "overlap_intel_motorola": HEAD + msg([sig("S", "8|8@1+"), sig("T", "15|8@0+")]),
    "overlap_under_one_mux_value": HEAD + msg([sig("Sel", "0|4@1+", mux="M"),
                                               sig("X", "8|8@1+", mux="m1"),
                                               sig("Y", "12|8@1+", mux="m1")]),
    # multiplexed signals of different multiplexer values do not clash; Intel 0|8 and
    # Motorola 15|8 are bytes 0 and 1
    "mux_values_share_bits": HEAD + msg([sig("Sel", "0|4@1+", mux="M"),
                                         sig("X", "8|16@1+", mux="m1"),
                                         sig("Y", "8|8@1+", mux="m2"),
                                         sig("Z", "15|8@0+", mux="m3")]),
    "intel_and_motorola_apart": HEAD + msg([sig("S", "0|8@1+"), sig("T", "15|8@0+")]),
    # scalings that overflow the generated code's types
    "factor_1e308": HEAD + msg([sig("S", "0|8@1+", "(1e308,0)")]),
    "scaling_overflows_double": HEAD + msg([sig("S", "0|64@1+", "(1e300,0)")]),
    "float32_scaled_overflows_float": HEAD + msg([sig("S", "0|32@1+", "(1e10,0)")]) +
    "SIG_VALTYPE_ 1 S : 1;\n",
    "offset_beyond_float": HEAD + msg([sig("S", "0|8@1+", "(1,1e39)")]),
    # names that clash with the generated code
    "message_dispatch": HEAD + msg([sig("S", "0|8@1+")], name="dispatch"),
    "message_Meta": HEAD + msg([sig("S", "0|8@1+")], name="Meta"),
    "message_class_and_class_": HEAD + msg([sig("S", "0|8@1+")], name="class") +
    msg([sig("S", "0|8@1+")], name="class_", frame_id=2),
    "message_dispatch_to_node": HEAD + msg([sig("S", "0|8@1+")], name="dispatch_to_A"),
    "signal_RawType": HEAD + msg([sig("RawType", "0|8@1+")]),
    "signal_NULL": HEAD + msg([sig("NULL", "0|8@1+")]),
    "keyword_names_renamed": HEAD + msg([sig("int", "0|8@1+"), sig("Raw", "8|8@1+")],
                                        name="struct"),
    # a byte order mark; a database without messages
    "bom": "\ufeff" + HEAD + msg([sig("S", "0|8@1+")]),
    "no_message": HEAD + 'CM_ "nothing but a comment";\n',
    # bounded resources
    "comment_5mb": HEAD + msg([sig("S", "0|8@1+")]) + 'CM_ BO_ 1 "' + "x\n" * 2500000 + '";\n',
    "line_70000": HEAD + msg([sig("S", "0|8@1+")]) + 'CM_ BO_ 1 "' + "x" * 70000 + '";\n',
    "mux_ranges_70": HEAD + msg([sig("Sel", "0|8@1+", mux="M"), sig("X", "8|8@1+", mux="m0")]) +
    "SG_MUL_VAL_ 1 X Sel " + ", ".join(f"{k}-{k}" for k in range(70)) + ";\n",
    "mux_levels_20": HEAD + msg([sig("S0", "0|1@1+", mux="M")] +
                                [sig(f"S{k}", f"{k}|1@1+", mux="m1M") for k in range(1, 20)]) +
    "".join(f"SG_MUL_VAL_ 1 S{k} S{k - 1} 1-1;\n" for k in range(1, 20)),
    "signals_per_message_1030": HEAD + msg([sig("Sel", "0|8@1+", mux="M")] +
                                           [sig(f"X{k}", "8|8@1+", mux=f"m{k}")
                                            for k in range(1030)]),
    "signals_in_file_16448": HEAD + "".join(msg([sig(f"S{k}", f"{k}|1@1+") for k in range(64)],
                                                name=f"M{i}", frame_id=i) for i in range(1, 258)),
    "file_9mib": HEAD + msg([sig("S", "0|8@1+")]) + 'CM_ "abc";\n' * 860000,
    "code_over_64mib": HEAD + "".join(msg([sig("x" * 2000 + str(k), f"{k}|1@1+")
                                           for k in range(64)], name=f"M{i}", frame_id=i)
                                      for i in range(1, 33)),
}

if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in KINDS:
        sys.exit("usage: make_dbc.py KIND\nkinds: " + " ".join(KINDS))
    sys.stdout.buffer.write(KINDS[sys.argv[1]].encode("utf-8"))
