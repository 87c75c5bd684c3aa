#!/usr/bin/env python3
"""Mutation fuzzing of dbcgen over the real DBC files (docs/can.md, "Generator").

The contract: for any input dbcgen exits 0 with C++ that compiles, or exits 3 with
"file:line: ..." as its last stderr line (earlier lines only "file:line: warning: ..."); never
a traceback, never a hang. Cases are small DBCs cut from the real files (their header, a few
messages and the lines about them; sometimes a whole small file), mutated with a seeded RNG:
byte flips, line duplication/deletion, numbers set to extremes, names swapped to identifiers
the generated code uses, and huge repeats up to MAX_CASE_BYTES. dbcgen runs in-process (no
interpreter start per case) under a per-case alarm; a sample of the exit-0 outputs is compiled
with the project's warnings, next to the fuzzing, one compile at a time.

Usage: fuzz_mutation.py --dbcgen tools/dbcgen/dbcgen.py --root REPO --work DIR
                        [--seconds 25] [--seed 1] [--compiles 6] [--cxx g++] DBC...
Exit status 1 if anything broke the contract; each finding's input is kept in DIR/findings/.
"""

import argparse
import contextlib
import importlib.util
import io
import os
import random
import re
import resource
import shutil
import signal
import subprocess
import sys
import time
import traceback

MAX_CASE_BYTES = 256 * 1024  # repeats stay within this; dbcgen's limits are what is tested
CASE_TIMEOUT_S = 10
KEYWORD_RE = re.compile(r"(BO_|BU_|BA_DEF_|BA_DEF_DEF_|BA_|CM_|VAL_TABLE_|VAL_|SIG_VALTYPE_|"
                        r"SG_MUL_VAL_|VERSION|NS_|BS_|EV_|BO_TX_BU_)\b")
REF_RE = re.compile(r"(?:CM_ (?:BO_|SG_)|BA_ \"[^\"]*\" (?:BO_|SG_)|VAL_|SIG_VALTYPE_|"
                    r"SG_MUL_VAL_|BO_TX_BU_) (\d+)")
NUMBER_RE = re.compile(r"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")
NAME_RE = re.compile(r"(?:BO_ \d+ |SG_ )([A-Za-z_][A-Za-z0-9_]*)")
EXTREMES = ["0", "-0", "1", "-1", "7", "8", "9", "63", "64", "65", "511", "512", "2047", "2048",
            "255", "256", "65535", "4294967295", "4294967296", "2147483648", "3758096383",
            "-2147483649", "9223372036854775807", "-9223372036854775808",
            "18446744073709551615", "18446744073709551616", "1e308", "-1e308", "1.8e308",
            "1e38", "3.5e38", "-3.5e38", "1e-38", "1e-45", "1e-308", "1e-320", "1e400", "1e-400",
            "1e401", "1e-99999999", "0.000001", "123456789012345678901", "9" * 63, "9" * 70,
            "1." + "0" * 60, "0.5", "-0.25"]
RESERVED = ["dispatch", "Meta", "Raw", "Validity", "kId", "kName", "Phys", "std", "busrange",
            "class", "class_", "int", "NULL", "INT8_MAX", "UINT32_C", "_GNU_SOURCE", "__x",
            "offsetof", "Handler", "Context", "F", "M", "msg", "raw", "d", "out", "data",
            "pack", "unpack", "encode", "decode", "to_raw", "from_raw", "Tag", "detail",
            "reflect", "Message", "SignalInfo", "sign_extend", "RawType", "PhysType", "kUnit",
            "kError", "for_each_message", "dispatch_to_A", "VECTOR__INDEPENDENT_SIG_MSG",
            "Vector__XXX", "value", "present", "status", "x" * 200]
SNIPPETS = [
    'CM_ "ends in a backslash \\\\";\n',
    'CM_ BO_ 1 "a \\" quote and a line\nbreak\\";\n',
    'VAL_TABLE_ T 0 "a\\"b" 1 "c\\\\" 2 "\x01" ;\n',
    'BO_ 1 Deep: 8 A\n SG_ S0 M : 0|2@1+ (1,0) [0|0] "" A\n' + "".join(
        f' SG_ S{k} m1M : {2 * k}|2@1+ (1,0) [0|0] "" A\n' for k in range(1, 24)) +
    "".join(f"SG_MUL_VAL_ 1 S{k} S{k - 1} 1-1;\n" for k in range(1, 24)),
    "SG_MUL_VAL_ 1 S1 S0 " + ", ".join(f"{k}-{k}" for k in range(80)) + ";\n",
    'BO_ 2 Many: 8 A\n' + "".join(f' SG_ X{k} m{k} : 8|8@1+ (1,0) [0|0] "" A\n'
                                  for k in range(1100)) + ' SG_ Sel M : 0|8@1+ (1,0) [0|0] "" A\n',
    'BO_ 3 Unit: 8 A\n SG_ U : 0|8@1+ (1,0) [0|0] "\\"\\\\\x00\t" A\n',
    'BO_ 4 Mux: 8 A\n SG_ Sel M : 0|4@1+ (1,0) [0|0] "" A\n SG_ Q m' + "9" * 30 +
    ' : 8|8@1+ (1,0) [0|0] "" A\n',
    "\ufeff",
]


def load_dbcgen(path):
    spec = importlib.util.spec_from_file_location("dbcgen_under_fuzz", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def statements(text):
    """Top-level statements as lists of lines (a line inside a quoted string continues one)."""
    out, in_string = [], False
    for line in text.splitlines(keepends=True):
        if not in_string and KEYWORD_RE.match(line) or not out:
            out.append([line])
        else:
            out[-1].append(line)
        in_string ^= (len(re.findall(r'(?<!\\)"', line)) % 2 == 1)
    return ["".join(s) for s in out]


class Base:
    """A real file cut into its header, messages and the statements about each message."""

    def __init__(self, path):
        self.path = path
        with open(path, "rb") as f:
            self.text = f.read().decode("latin-1")
        self.header, self.messages, self.refs, self.shared = [], [], {}, []
        for st in statements(self.text):
            if st.startswith("BO_ "):
                self.messages.append((st.split()[1], st))
            elif REF_RE.match(st):
                self.refs.setdefault(REF_RE.match(st).group(1), []).append(st)
            elif not self.messages:
                self.header.append(st)
            else:
                self.shared.append(st)  # BA_DEF_, VAL_TABLE_, database attributes

    def cut(self, rng):
        if len(self.text) < 16000 and rng.random() < 0.3:
            return self.text
        picked = rng.sample(self.messages, min(len(self.messages), rng.randint(1, 5)))
        body = "".join(st for _, st in picked)
        refs = "".join(st for mid, _ in picked for st in self.refs.get(mid, []))
        defs = [st for st in self.shared if not st.startswith("BA_ ")]
        return "".join(self.header) + body + "".join(defs) + refs


def mutate(text, rng, bases):
    kinds = []
    for _ in range(rng.choice((1, 1, 1, 2, 3))):
        kind = rng.choice(("flip", "flip", "line", "line", "number", "number", "number", "name",
                           "name", "name", "repeat", "snippet", "overlap", "truncate"))
        kinds.append(kind)
        lines = text.splitlines(keepends=True) or [""]
        if kind == "flip" and text:
            i = rng.randrange(len(text))
            ch = rng.choice(['"', "\\", "\n", "\x00", "\xff", ";", ":", "|", "@", "-", "M", " ",
                             chr(ord(text[i]) ^ (1 << rng.randrange(7)))])
            text = text[:i] + ch + text[i + 1:]
        elif kind == "line":
            i = rng.randrange(len(lines))
            op = rng.randrange(3)
            if op == 0:
                lines.insert(i, lines[i])
            elif op == 1:
                del lines[i]
            else:
                j = rng.randrange(len(lines))
                lines[i], lines[j] = lines[j], lines[i]
            text = "".join(lines)
        elif kind == "number":
            spots = list(NUMBER_RE.finditer(text))
            if spots:
                m = rng.choice(spots)
                text = text[:m.start()] + rng.choice(EXTREMES) + text[m.end():]
        elif kind == "name":
            spots = list(NAME_RE.finditer(text))
            if spots:
                m = rng.choice(spots)
                others = [s.group(1) for s in spots]
                new = rng.choice(RESERVED + [rng.choice(others), rng.choice(others) + "Values"])
                text = text[:m.start(1)] + new + text[m.end(1):]
        elif kind == "repeat" and text:
            i = rng.randrange(len(text))
            piece = text[i:i + rng.choice((1, 8, 60, 400))]
            times = max(1, (MAX_CASE_BYTES - len(text)) // max(1, len(piece)))
            times = rng.choice((times, times // 4, 100, 2))
            text = text[:i] + piece * times + text[i:]
        elif kind == "snippet":
            i = rng.choice((0, len(text)))
            text = text[:i] + rng.choice(SNIPPETS) + text[i:]
        elif kind == "overlap":
            sg = [k for k, line in enumerate(lines) if line.lstrip().startswith("SG_ ")]
            if sg:
                k = rng.choice(sg)
                lines.insert(k + 1, re.sub(r"SG_ (\w+)", r"SG_ \1_2", lines[k], count=1))
                text = "".join(lines)
        elif kind == "truncate" and text:
            text = text[:rng.randrange(len(text))]
    return text[:MAX_CASE_BYTES * 2], "+".join(kinds)


class Timeout(Exception):
    pass


def on_alarm(signum, frame):
    raise Timeout()


def run_case(gen, path, out_dir, lenient):
    argv = [path, "--out-dir", os.path.join(out_dir, "dbc"), "--name", "fz", "--namespace", "fz",
            "--include-prefix", "dbc/", "--phys-type", "float" if "busrange" in path else "double"]
    if lenient:
        argv.append("--lenient")
    err = io.StringIO()
    signal.alarm(CASE_TIMEOUT_S)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = gen.main(argv)
    except Timeout:
        return None, f"hang: no result after {CASE_TIMEOUT_S} s"
    except BaseException:  # noqa: B902 - anything escaping is a finding, SystemExit included
        return None, "traceback:\n" + traceback.format_exc(limit=-4)
    finally:
        signal.alarm(0)
    lines = err.getvalue().splitlines()
    want = re.escape(path) + r":\d+: "
    warnings_ok = all(re.match(want + "warning: ", line) for line in lines[:-1] if rc == 3) and \
        all(re.match(want + "warning: ", line) for line in lines if rc == 0)
    if rc == 3 and lines and re.match(want, lines[-1]) and warnings_ok:
        return 3, lines[-1]
    if rc == 0 and warnings_ok:
        return 0, ""
    return None, f"exit {rc} with stderr {err.getvalue()[-600:]!r}"


def compile_commands(cxx, root, out_dir):
    """The generated source with the core's flags; a TU using every template with the host's."""
    header = os.path.join(out_dir, "dbc", "fz.hpp")
    with open(header, encoding="utf-8") as f:
        text = f.read()
    handlers = sorted(set(re.findall(r"handler\.(on_\w+)\(msg", text)))
    nodes = sorted(set(re.findall(r"busrange::Status (dispatch_to_\w+)\(", text)))
    use = ['#include "dbc/fz.hpp"', '#include "dbc/fz_reflect.hpp"', "struct H {"]
    use += [f"  template <typename A, typename B> void {h}(const A&, const B&) {{}}"
            for h in handlers]
    use += ["};", "void use_all() {", "  std::uint8_t d[64] = {};", "  H h;",
            "  static_cast<void>(h);",
            "  static_cast<void>(fz::dispatch(0, false, d, 8, [](const auto&, const auto&) {}));"]
    use += [f"  static_cast<void>(fz::{n}(0, false, d, 8, h));" for n in nodes]
    use += ["  fz::for_each_message([](auto tag) {", "    using M = typename decltype(tag)::type;",
            "    typename M::Raw raw{};",
            "    static_cast<void>(fz::reflect::Message<M>::get_raw(raw, 0));", "  });", "}"]
    tu = os.path.join(out_dir, "use.cpp")
    with open(tu, "w", encoding="utf-8") as f:
        f.write("\n".join(use) + "\n")
    base = [cxx, "-std=c++17", "-fsyntax-only", "-ffp-contract=off", f"-I{root}",
            f"-I{out_dir}"]
    core = ["-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Wsign-conversion",
            "-Wdouble-promotion", "-Wshadow", "-Wcast-align", "-Wnull-dereference", "-Werror",
            "-fno-exceptions", "-fno-rtti"]
    host = ["-Wall", "-Wextra", "-Wpedantic", "-Wshadow", "-Werror"]
    return [base + core + [os.path.join(out_dir, "dbc", "fz.cpp")], base + host + [tu]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dbcgen", required=True)
    ap.add_argument("--root", required=True, help="repository root (generated includes)")
    ap.add_argument("--work", required=True, help="scratch folder; findings/ keeps inputs")
    ap.add_argument("--seconds", type=float, default=25)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--compiles", type=int, default=6, help="exit-0 outputs to compile")
    ap.add_argument("--cxx", default="g++")
    ap.add_argument("dbc", nargs="+")
    args = ap.parse_args()

    # A case that explodes must fail here, not take the machine's memory.
    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
    signal.signal(signal.SIGALRM, on_alarm)
    gen = load_dbcgen(args.dbcgen)
    bases = [Base(p) for p in args.dbc]
    rng = random.Random(args.seed)
    shutil.rmtree(args.work, ignore_errors=True)
    findings_dir = os.path.join(args.work, "findings")
    os.makedirs(findings_dir)
    case_dir = os.path.join(args.work, "case")
    compile_dir = os.path.join(args.work, "compile")

    counts = {"ok": 0, "error": 0, "compiled": 0}
    findings, errors_seen = [], {}
    pending = None  # (process, remaining commands, case name)
    start = time.monotonic()
    n = 0

    def finish_compile(proc, name):
        out = proc.communicate()[0].decode(errors="replace")
        if proc.returncode == 0:
            return True
        findings.append((name, "does not compile:\n" + "\n".join(out.splitlines()[:12])))
        for f in os.listdir(compile_dir):
            if f.startswith("case"):
                shutil.copy(os.path.join(compile_dir, f), findings_dir)
        return False

    while time.monotonic() - start < args.seconds:
        n += 1
        base = bases[n % len(bases)]
        text, kinds = mutate(base.cut(rng), rng, bases)
        lenient = base.path.endswith(".dbc") and "busrange.dbc" not in base.path and \
            os.path.basename(base.path) != "features.dbc"
        name = f"case{n:05d}_{os.path.basename(base.path)}"
        os.makedirs(case_dir, exist_ok=True)
        path = os.path.join(case_dir, name)
        with open(path, "wb") as f:
            f.write(text.encode("latin-1", errors="replace"))
        rc, what = run_case(gen, path, case_dir, lenient)
        if rc is None:
            findings.append((name, f"[{kinds}] {what}"))
            shutil.copy(path, findings_dir)
        elif rc == 3:
            counts["error"] += 1
            key = re.sub(r"'[^']*'|\d+", "_", what.split(": ", 1)[1])
            errors_seen[key] = errors_seen.get(key, 0) + 1
        else:
            counts["ok"] += 1
        if pending:
            proc, rest, pname = pending
            if proc.poll() is not None:
                ok = finish_compile(proc, pname)
                if ok and rest:
                    pending = (subprocess.Popen(rest[0], stdout=subprocess.PIPE,
                                                stderr=subprocess.STDOUT), rest[1:], pname)
                else:
                    counts["compiled"] += ok
                    pending = None
        # Compile exit-0 cases one at a time beside the fuzzing, mostly those whose names,
        # numbers or strings were changed: what the generator could get wrong in C++.
        interesting = any(k in kinds for k in ("name", "number", "snippet", "flip"))
        if rc == 0 and not pending and counts["compiled"] + len(findings) < args.compiles and \
                (interesting or n % 5 == 0):
            shutil.rmtree(compile_dir, ignore_errors=True)
            shutil.copytree(os.path.join(case_dir, "dbc"), os.path.join(compile_dir, "dbc"))
            shutil.copy(path, compile_dir)
            cmds = compile_commands(args.cxx, args.root, compile_dir)
            pending = (subprocess.Popen(cmds[0], stdout=subprocess.PIPE,
                                        stderr=subprocess.STDOUT), cmds[1:], f"{name} [{kinds}]")
        os.remove(path)
    if pending:  # the last compile is waited for: it may be the one that fails
        proc, rest, pname = pending
        ok = finish_compile(proc, pname)
        for cmd in rest if ok else []:
            ok = finish_compile(subprocess.Popen(cmd, stdout=subprocess.PIPE,
                                                 stderr=subprocess.STDOUT), pname)
        counts["compiled"] += ok
    elapsed = time.monotonic() - start
    print(f"dbcgen mutation fuzz: seed {args.seed}, {n} cases in {elapsed:.1f} s "
          f"({n / elapsed:.0f} cases/s): {counts['ok']} generated, {counts['error']} file:line "
          f"errors, {counts['compiled']} outputs compiled, {len(findings)} findings")
    print("errors by kind (most frequent first):")
    for key, count in sorted(errors_seen.items(), key=lambda kv: -kv[1])[:15]:
        print(f"  {count:6d}  {key}")
    for name, what in findings:
        print(f"FINDING {name}: {what}")
    if findings:
        print(f"inputs of the findings: {findings_dir}")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
