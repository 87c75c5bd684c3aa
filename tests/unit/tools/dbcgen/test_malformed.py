#!/usr/bin/env python3
"""Malformed DBC input: dbcgen must exit 3 with "file:line: ..." on stderr (4: cannot read).

Usage: test_malformed.py path/to/dbcgen.py [CXX]. Also: inputs that must be accepted (a BOM,
odd strings, multiplexed signals sharing bits, overlaps in --lenient) exit 0, with the warnings
expected, and their code compiles with the core's flags (CXX, default g++).
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile

GOOD_HEAD = 'VERSION ""\nNS_ :\nBS_:\nBU_: A\n'
SIG = 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] "" A\n'  # lines 5 and 6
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
    # Reliability, part 1: inputs once accepted (or crashing, or slow), and what the fuzz
    # harness (fuzz_mutation.py) found.
    ("overlapping signals", GOOD_HEAD + SIG + ' SG_ T : 4|8@1+ (1,0) [0|0] "" A\n', 7,
     "signals 'S' (line 6) and 'T' share payload bits 4-7 and can be in the same frame"),
    ("overlap with the multiplexer", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ Sel M : 0|4@1+ (1,0) [0|0] '
     '"" A\n SG_ X m1 : 2|8@1+ (1,0) [0|0] "" A\n', 7, "share payload bits 2-3"),
    ("overlap under nested multiplexers", GOOD_HEAD + 'BO_ 1 M: 8 A\n'
     ' SG_ Sel M : 0|4@1+ (1,0) [0|0] "" A\n SG_ Sub m1M : 4|4@1+ (1,0) [0|0] "" A\n'
     ' SG_ X m0 : 8|8@1+ (1,0) [0|0] "" A\n SG_ Y m3 : 12|8@1+ (1,0) [0|0] "" A\n'
     'SG_MUL_VAL_ 1 Sub Sel 1-1;\nSG_MUL_VAL_ 1 X Sub 0-0;\nSG_MUL_VAL_ 1 Y Sel 1-2;\n', 9,
     "'X' (line 8) and 'Y' share payload bits 12-15"),
    ("factor 1e308 in float", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1e308,0) [0|0] "" A\n',
     6, "the factor 1e+308 is out of float's range"),
    ("factor beyond double", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1e309,0) [0|0] "" A\n',
     6, "out of float's range"),
    ("minimum below float", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [1e-45|1] "" A\n',
     6, "the minimum 1e-45 is out of float's range"),
    ("scaled float32 overflows", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|32@1+ (1e300,0) [0|0] '
     '"" A\nSIG_VALTYPE_ 1 S : 1;\n', 6, "overflows double", ["--phys-type", "double"]),
    ("huge exponent", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1e-99999999,0) [0|0] "" A\n',
     6, "the exponent is beyond +-400"),
    ("long number", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : ' + "9" * 5000 + '|8@1+ (1,0) [0|0] "" A\n',
     6, "a number of 5000 characters"),
    ("message named dispatch", GOOD_HEAD + SIG.replace(" M:", " dispatch:"), 5,
     "its struct 'dispatch' clashes with a name of the generated code"),
    ("message named Meta", GOOD_HEAD + SIG.replace(" M:", " Meta:"), 5,
     "clashes with a member of every message struct"),
    ("message named as a template parameter", GOOD_HEAD + SIG.replace(" M:", " Handler:"), 5,
     "its struct 'Handler' clashes"),
    ("message named as a node's dispatcher", GOOD_HEAD + SIG.replace(" M:", " dispatch_to_A:"),
     5, "clashes with the dispatcher of node 'A'"),
    ("keyword renamed onto another message", GOOD_HEAD + SIG.replace(" M:", " class_:") +
     'BO_ 2 class: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] "" A\n', 7,
     "its struct 'class_' clashes with message 'class_'"),
    ("message named as a macro", GOOD_HEAD + SIG.replace(" M:", " INT8_MAX:"), 5,
     "a C++ macro or reserved identifier"),
    ("signal named as a reserved identifier", GOOD_HEAD + SIG.replace("SG_ S ", "SG_ _GNU_SOURCE "),
     6, "a C++ macro or reserved identifier"),
    ("signal named Phys", GOOD_HEAD + SIG.replace("SG_ S ", "SG_ Phys "), 6,
     "'Phys' in struct 'M' clashes with a name the struct uses"),
    ("signal named as a Meta member", GOOD_HEAD + SIG.replace("SG_ S ", "SG_ RawType "), 6,
     "a member of its Meta::RawType"),
    ("signal renamed onto another", GOOD_HEAD + SIG + ' SG_ Raw_ : 8|8@1+ (1,0) [0|0] "" A\n'
     ' SG_ Raw : 16|8@1+ (1,0) [0|0] "" A\n', 8, "'Raw_' in struct 'M' clashes with signal 'Raw_'"),
    ("value table named as a signal", GOOD_HEAD + SIG + ' SG_ SValues : 8|8@1+ (1,0) [0|0] "" A\n'
     'VAL_ 1 S 0 "Off" ;\n', 7, "'SValues' in struct 'M' clashes with signal 'S'"),
    ("empty file", "", 1, "the database has no message (BO_)"),
    ("no message", GOOD_HEAD + 'CM_ "nothing";\n', 1, "the database has no message"),
    ("invalid UTF-8 after a BOM", b"\xef\xbb\xbf" + (GOOD_HEAD + SIG).encode() + b'CM_ "\xff";\n',
     7, "invalid UTF-8"),
    ("long line", GOOD_HEAD + SIG + "CM_ BO_ 1 \"" + "x" * 70000 + "\";\n", 7,
     "a line of 70013 characters; the limit is 65536"),
    ("5 MB comment", GOOD_HEAD + SIG + "CM_ BO_ 1 \"" + "x\n" * 2500000 + "\";\n", 7,
     "a quoted string (comment, unit, description) of 5000000 characters; the limit is 65536"),
    ("too many signals", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ Sel M : 0|8@1+ (1,0) [0|0] "" A\n' +
     "".join(f' SG_ X{k} m{k} : 8|8@1+ (1,0) [0|0] "" A\n' for k in range(1030)), 1030,
     "message 'M' has more than 1024 signals"),
    ("too many multiplexer ranges", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ Sel M : 0|8@1+ (1,0) [0|0] '
     '"" A\n SG_ X m0 : 8|8@1+ (1,0) [0|0] "" A\nSG_MUL_VAL_ 1 X Sel ' +
     ", ".join(f"{k}-{k}" for k in range(70)) + ";\n", 8, "more than 64 ranges"),
    ("deep multiplexers", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S0 M : 0|1@1+ (1,0) [0|0] "" A\n' +
     "".join(f' SG_ S{k} m1M : {k}|1@1+ (1,0) [0|0] "" A\n' for k in range(1, 20)) +
     "".join(f"SG_MUL_VAL_ 1 S{k} S{k - 1} 1-1;\n" for k in range(1, 20)), 23,
     "nested in more than 16 multiplexer levels"),
    ("long multiplexer value", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ Sel M : 0|8@1+ (1,0) [0|0] "" A\n'
     ' SG_ X m' + "9" * 5000 + ' : 8|8@1+ (1,0) [0|0] "" A\n', 7, "N up to 20 digits"),
    # Found by fuzz_mutation.py: a string token in "found ..." put its newlines in the message;
    # a [min|max] outside what the bits carry made a negative raw maximum; a raw value
    # described twice made a duplicate case.
    ("range outside the bits", GOOD_HEAD + SIG.replace("[0|0]", "[300|400]"), 6,
     "[min|max] holds no raw value of its scaling in its 8 bits"),
    ("raw value described twice", GOOD_HEAD + SIG + 'VAL_ 1 S 0 "L3" 1 "L4" 0 "Shifting" ;\n', 7,
     "signal 'S': VAL_ describes raw value 0 twice"),
    ("error shows a string on one line", GOOD_HEAD + 'BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) '
     '"a\nb\nc" [0|0] "" A\n', 6, "expected '[', found '\"a\\x0ab\\x0ac\"'"),
    # Bounded resources (issue 15): the file's size, its signals and the generated code are
    # limited before they cost seconds and gigabytes (8 MiB of tokens took 0.9 GB; 128,000
    # signals 24 s and 1.1 GB before the output limit was met).
    ("file beyond 8 MiB", GOOD_HEAD + SIG + 'CM_ "abc";\n' * 800000, 762601,
     "the file is larger than 8 MiB, the limit"),
    ("too many signals in the file", GOOD_HEAD + "".join(
        f'BO_ {i} M{i}: 8 A\n' + "".join(f' SG_ S{k} : {k}|1@1+ (1,0) [0|0] "" A\n'
                                          for k in range(64)) for i in range(1, 258)), 16646,
     "more than 16384 signals in the file, the limit"),
    ("generated code beyond 64 MiB", GOOD_HEAD + "".join(
        f"BO_ {i} M{i}: 8 A\n" + "".join(f' SG_ {"x" * 2000}{k} : {k}|1@1+ (1,0) [0|0] "" A\n'
                                         for k in range(64)) for i in range(1, 33)), 5,
     "the generated code would be more than the limit of 64 MiB (32 messages, 2048 signals"),
    ("long multiplexer indicator shown short", GOOD_HEAD + 'BO_ 1 M: 8 A\n'
     ' SG_ Sel M : 0|8@1+ (1,0) [0|0] "" A\n SG_ X m' + "9" * 5000 + ' : 8|8@1+ (1,0) [0|0] "" A\n',
     7, "found 'm999999999999999999999999999999999999999...'"),
]
# dbcgen exits 3 for a refused DBC and 4 for a file it cannot read (the README's exit codes).
UNREADABLE = [("no such file", "no_such.dbc", "cannot read: No such file or directory"),
              ("a folder", ".", "cannot read: Is a directory")]


# Accepted: (name, text, options, warnings expected on stderr ("line: words"), in order).
ACCEPTED = [
    ("odd strings and a BOM", "\ufeff" + GOOD_HEAD + 'BO_ 1 M: 8 A\n'
     ' SG_ S : 0|8@1+ (1,0) [0|0] "a\\"b\\\\\nc\x01" A\n SG_ M : 8|8@1+ (1,0) [0|0] "" A\n'
     'CM_ BO_ 1 "ends in a backslash \\\\";\nCM_ SG_ 1 S "\x00 control\x7f";\n'
     'VAL_ 1 S 0 "quote \\" and \\\\" 1 "line\nbreak" ;\n', [], []),
    # Multiplexed signals of different multiplexer values share bits by design.
    ("multiplexed signals share bits", GOOD_HEAD + 'BO_ 1 M: 8 A\n'
     ' SG_ Sel M : 0|4@1+ (1,0) [0|0] "" A\n SG_ Sub m1M : 4|4@1+ (1,0) [0|0] "" A\n'
     ' SG_ X m0 : 8|8@1+ (1,0) [0|0] "" A\n SG_ Y m2 : 8|16@1+ (1,0) [0|0] "" A\n'
     ' SG_ Z m0 : 4|12@1+ (1,0) [0|0] "" A\n'
     'SG_MUL_VAL_ 1 Sub Sel 1-1;\nSG_MUL_VAL_ 1 X Sub 0-0;\nSG_MUL_VAL_ 1 Y Sel 2-3;\n'
     'SG_MUL_VAL_ 1 Z Sel 0-0;\n', [], []),
    ("lenient overlap is a warning", GOOD_HEAD + SIG + ' SG_ T : 4|8@1+ (1,0) [0|0] "" A\n',
     ["--lenient"], ["7: warning: message 'M': signals 'S' (line 6) and 'T' share payload bits "
                     "4-7 and can be in the same frame; both kept"]),
    ("lenient raw value described twice", GOOD_HEAD + SIG + 'VAL_ 1 S 0 "a" 0 "b" ;\n',
     ["--lenient"], ["7: warning: signal 'S': VAL_ describes raw value 0 twice; the first kept"]),
]


def write_case(tmp, name, text):
    path = os.path.join(tmp, name.replace(" ", "_") + ".dbc")
    with open(path, "wb") as f:
        f.write(text if isinstance(text, bytes) else text.encode("utf-8"))
    return path


def check_accepted(gen, cxx, tmp):
    root = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(gen)), "..", ".."))
    failures = 0
    for k, (name, text, options, warnings) in enumerate(ACCEPTED):
        path = write_case(tmp, name, text)
        out = os.path.join(tmp, f"ok{k}")
        r = subprocess.run([sys.executable, gen, path, "--out-dir", os.path.join(out, "dbc"),
                            "--name", "x", "--namespace", "x", "--include-prefix", "dbc/"] +
                           options, capture_output=True, text=True)
        want = [f"{path}:{w}" for w in warnings]
        if r.returncode != 0 or r.stderr.splitlines() != want:
            failures += 1
            print(f"FAIL {name}: exit {r.returncode}, stderr {r.stderr.strip()!r}, wanted exit 0 "
                  f"and {want!r}")
            continue
        # clang too when there is one: it warns where g++ does not (`if ((a == b))`).
        clang = shutil.which("clang++")
        for compiler in dict.fromkeys([cxx] + ([clang] if clang else [])):
            failures += compile_fails(name, compiler, root, out, r.stderr.strip())
    return failures


def compile_fails(name, cxx, root, out, warnings):
    c = subprocess.run([cxx, "-std=c++17", "-fsyntax-only", "-Wall", "-Wextra", "-Wpedantic",
                        "-Wconversion", "-Wsign-conversion", "-Wshadow", "-Werror",
                        f"-I{root}", f"-I{out}", os.path.join(out, "dbc", "x.cpp")],
                       capture_output=True, text=True)
    if c.returncode != 0:
        print(f"FAIL {name}: the generated code does not compile with {cxx}:\n{c.stderr[:2000]}")
        return 1
    print(f"ok   {name}: exit 0, compiles with {os.path.basename(cxx)}" +
          (f", {warnings}" if warnings else ""))
    return 0


def main():
    gen = sys.argv[1]
    cxx = sys.argv[2] if len(sys.argv) > 2 else "g++"
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, text, line, words, *options in CASES:
            path = write_case(tmp, name, text)
            try:  # a hang is a failure too (1e-99999999 once took minutes)
                r = subprocess.run([sys.executable, gen, path, "--out-dir", tmp, "--name", "x",
                                    "--namespace", "x"] + (options[0] if options else []),
                                   capture_output=True, text=True, timeout=60)
            except subprocess.TimeoutExpired:
                failures += 1
                print(f"FAIL {name}: no result after 60 s")
                continue
            want = f"{path}:{line}: "
            # The error is the last line; only file:line warnings may come before it.
            lines = r.stderr.splitlines()
            clean = len(lines) >= 1 and all(re.match(re.escape(path) + r":\d+: warning: ", x)
                                            for x in lines[:-1])
            if r.returncode != 3 or not clean or not lines[-1].startswith(want) or \
                    words not in lines[-1]:
                failures += 1
                print(f"FAIL {name}: exit {r.returncode}, stderr {r.stderr.strip()!r}, "
                      f"wanted {want!r} and {words!r}")
            else:
                print(f"ok   {name}: {lines[-1][:160]}")
        for name, path, words in UNREADABLE:
            path = os.path.join(tmp, path)
            r = subprocess.run([sys.executable, gen, path, "--out-dir", tmp, "--name", "x",
                                "--namespace", "x"], capture_output=True, text=True, timeout=60)
            if r.returncode != 4 or r.stderr != f"{path}: {words}\n":
                failures += 1
                print(f"FAIL {name}: exit {r.returncode}, stderr {r.stderr.strip()!r}, wanted exit 4 "
                      f"and {path}: {words}")
            else:
                print(f"ok   {name}: {r.stderr.strip()}")
        failures += check_accepted(gen, cxx, tmp)
        r = subprocess.run([sys.executable, gen, "--help"], capture_output=True, text=True)
        if r.returncode != 0 or "--phys-type" not in r.stdout:
            failures += 1
            print("FAIL --help")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
