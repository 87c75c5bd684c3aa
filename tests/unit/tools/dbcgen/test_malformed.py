#!/usr/bin/env python3
"""Malformed DBC input: dbcgen must exit 1 with "file:line: ..." on stderr.

Usage: test_malformed.py path/to/dbcgen.py
"""

import os
import subprocess
import sys
import tempfile

GOOD_HEAD = 'VERSION ""\nNS_ :\nBS_:\nBU_: A\n'
# (name, text, line of the error, words the message must contain)
CASES = [
    ("missing colon", GOOD_HEAD + "BO_ 1 M 8 A\n", 5, "expected ':'"),
    ("bad byte order", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@2+ (1,0) [0|0] "" A\n', 6,
     "byte order"),
    ("bad sign", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1x (1,0) [0|0] "" A\n', 6, "'+'"),
    ("beyond payload", GOOD_HEAD + 'BO_ 1 M: 2 A\n SG_ S : 8|16@1+ (1,0) [0|0] "" A\n', 6,
     "does not fit"),
    ("unterminated string", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] "V A\n', 6,
     "unterminated string"),
    ("unknown keyword", GOOD_HEAD + "FOO_ 1;\n", 5, "expected a DBC keyword"),
    ("bad length", GOOD_HEAD + "BO_ 1 M: 9 A\n", 5, "CAN FD length"),
    ("standard id too big", GOOD_HEAD + "BO_ 2048 M: 8 A\n", 5, "11 bits"),
    ("zero factor", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (0,0) [0|0] "" A\n', 6, "factor"),
    ("VAL_ of unknown signal", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] "" A\n'
     'VAL_ 1 T 0 "x" ;\n', 7, "not in message"),
    ("float cannot round-trip", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|32@1+ (0.1,0) [0|0] "" A\n',
     6, "cannot round-trip"),
    ("float signal size", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|16@1+ (1,0) [0|0] "" A\n'
     "SIG_VALTYPE_ 1 S : 1;\n", 7, "32 bits"),
    ("missing semicolon at end", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] "" A\n'
     'CM_ BO_ 1 "x"\n', 7, "expected ';'"),
    ("crlf line numbers", GOOD_HEAD.replace("\n", "\r\n") + "BO_ 1 M 8 A\r\n", 5, "expected ':'"),
    ("ambiguous multiplexer", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ A M : 0|4@1+ (1,0) [0|0] "" A\n'
     ' SG_ B m1M : 4|4@1+ (1,0) [0|0] "" A\n SG_ C m1 : 8|8@1+ (1,0) [0|0] "" A\n', 7,
     "SG_MUL_VAL_"),
    # The handler a message's comment names must be the one its dispatcher calls.
    ("comment names another handler", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] "" A\n'
     'CM_ BO_ 1 "Handler: on_N. What M is";\n', 7, "its handler is 'on_M'"),
    ("handler of a message nobody receives", GOOD_HEAD + 'BO_ 1 M: 8 A\n'
     ' SG_ S : 0|8@1+ (1,0) [0|0] "" Vector__XXX\nCM_ BO_ 1 "Handler: on_M.";\n', 7,
     "no node of BU_ receives it"),
]


def main():
    gen = sys.argv[1]
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, text, line, words in CASES:
            path = os.path.join(tmp, name.replace(" ", "_") + ".dbc")
            with open(path, "w", newline="") as f:
                f.write(text)
            r = subprocess.run([sys.executable, gen, path, "--out-dir", tmp, "--name", "x",
                                "--namespace", "x"], capture_output=True, text=True)
            want = f"{path}:{line}: "
            if r.returncode != 1 or not r.stderr.startswith(want) or words not in r.stderr:
                failures += 1
                print(f"FAIL {name}: exit {r.returncode}, stderr {r.stderr.strip()!r}, "
                      f"wanted {want!r} and {words!r}")
            else:
                print(f"ok   {name}: {r.stderr.strip()}")
        r = subprocess.run([sys.executable, gen, "--help"], capture_output=True, text=True)
        if r.returncode != 0 or "--phys-type" not in r.stdout:
            failures += 1
            print("FAIL --help")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
