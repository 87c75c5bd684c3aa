#!/usr/bin/env python3
"""The bad-input suite: every case runs a command of busrange or busrange-ecu on a hostile or
careless input and checks its exit code and the message on stderr.

Each case runs in a fresh temporary folder, under a time limit and a file-size limit, so that a
regression can neither hang CI nor fill its disk; inputs are committed files or made here (plain
files and FIFOs, never a real device node). Cases are in cases.txt beside this script:

    name | expected exit code | regex that stderr must match | command
    (setup lines start with "  $ " and run in the case's folder before the command)

In commands: {busrange} {ecu} {data} {here} stand for the programs, data/, this folder;
{dbcgen} for the DBC generator (this Python running tools/dbcgen/dbcgen.py) and {fixtures} for
tests/fixtures.
A case also fails if its stdout (or, for a success, stderr) holds "nan" or "inf" as a number, or
if anything holds a Python traceback.

Usage: run_cases.py BUSRANGE BUSRANGE_ECU DATA_DIR [NAME_REGEX]
"""
import os
import re
import resource
import shlex
import subprocess
import sys
import tempfile
import time

TIME_LIMIT_S = 20
FILE_LIMIT_BYTES = 64 << 20  # no case needs to write more than 64 MiB
BAD_NUMBER = re.compile(r"(?<![A-Za-z_])[-+]?(nan|inf)(?![A-Za-z_])", re.IGNORECASE)


def load_cases(path):
    cases, current = [], None
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            if line.startswith("  $ "):
                if current is None:
                    sys.exit(f"{path}:{n}: a setup line before any case")
                current["setup"].append(line[4:].rstrip("\n"))
                continue
            parts = [p.strip() for p in line.rstrip("\n").split("|", 3)]
            if len(parts) != 4:
                sys.exit(f"{path}:{n}: expected 'name | code | regex | command'")
            current = {"name": parts[0], "code": int(parts[1]), "regex": parts[2], "cmd": parts[3],
                       "setup": [], "line": n}
            cases.append(current)
    return cases


def limit_resources():
    resource.setrlimit(resource.RLIMIT_FSIZE, (FILE_LIMIT_BYTES, FILE_LIMIT_BYTES))


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    subst = {"busrange": sys.argv[1], "ecu": sys.argv[2], "data": sys.argv[3],
             "here": os.path.dirname(os.path.abspath(__file__))}
    root = os.path.dirname(os.path.dirname(subst["here"]))
    subst["dbcgen"] = shlex.quote(sys.executable) + " " + shlex.quote(
        os.path.join(root, "tools", "dbcgen", "dbcgen.py"))
    subst["fixtures"] = os.path.join(root, "tests", "fixtures")
    only = re.compile(sys.argv[4]) if len(sys.argv) > 4 else None
    cases = load_cases(os.path.join(subst["here"], "cases.txt"))
    failed, ran, start = [], 0, time.monotonic()
    for case in cases:
        if only and not only.search(case["name"]):
            continue
        ran += 1
        with tempfile.TemporaryDirectory(prefix="bad_input_") as work:
            for step in case["setup"]:
                subprocess.run(step.format(**subst), shell=True, cwd=work, check=True,
                               stdout=subprocess.DEVNULL, preexec_fn=limit_resources, timeout=TIME_LIMIT_S)
            cmd = case["cmd"].format(**subst)
            try:
                p = subprocess.run(shlex.split(cmd), cwd=work, capture_output=True, text=True, errors="replace",
                                   stdin=subprocess.DEVNULL, preexec_fn=limit_resources, timeout=TIME_LIMIT_S)
                code, out, err = p.returncode, p.stdout, p.stderr
            except subprocess.TimeoutExpired:
                code, out, err = "timeout", "", ""
            problems = []
            if code != case["code"]:
                problems.append(f"exit {code}, expected {case['code']}")
            if not re.search(case["regex"], err):
                problems.append(f"stderr does not match /{case['regex']}/: {err.strip()[:300]!r}")
            for name, text in (("stdout", out), ("stderr", err)):
                if "Traceback (most recent call last)" in text:
                    problems.append(f"a Python traceback on {name}")
                m = BAD_NUMBER.search(text)
                # stderr may quote the user's own "nan" back; a result never holds one
                if m and (name == "stdout" or case["code"] == 0):
                    problems.append(f"{name} prints a non-number: {m.group(0)!r}")
            status = "ok" if not problems else "FAIL"
            print(f"[{status}] {case['name']} (cases.txt:{case['line']})")
            for pr in problems:
                print(f"       {pr}")
            if problems:
                failed.append(case["name"])
    print(f"bad_input: {ran - len(failed)} passed, {len(failed)} failed in {time.monotonic() - start:.1f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
