#!/usr/bin/env python3
"""The generated code of the feature fixture, checked in for review (docs/can.md).

tests/unit/tools/dbcgen/snapshot/ holds what dbcgen writes for tests/fixtures/dbc/features.dbc,
with the options CMake uses for it (dbcfx_features), so that a change of the generator shows
in a review as a diff of generated C++.

  snapshot.py check WORK_DIR   regenerate into WORK_DIR and diff against the snapshot: prints
                               the diff, exit status 1 on any difference (ctest dbcgen_snapshot);
                               never writes the snapshot.
  snapshot.py update           regenerate into the snapshot folder, after an intended change of
                               the generator; review `git diff tests/unit/tools/dbcgen/snapshot`
                               and commit it with the change.
"""

import difflib
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
SNAPSHOT_DIR = os.path.join(ROOT, "tests", "unit", "tools", "dbcgen", "snapshot")
FIXTURE = os.path.join(ROOT, "tests", "fixtures", "dbc", "features.dbc")
NAME = "dbcfx_features"
# As busrange_generate_dbc(TARGET dbcfx_features ... PHYS_TYPE double) in
# tests/unit/tools/dbcgen/CMakeLists.txt: the snapshot is the code test_dbcgen compiles.
OPTIONS = ["--name", NAME, "--namespace", "fx::features", "--include-prefix", "dbc/",
           "--phys-type", "double", "--fill-byte", "0x00"]
SUFFIXES = (".hpp", ".cpp")  # the generated files; the folder's README.md is not one


def generate(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    for name in generated_files(out_dir):
        os.remove(os.path.join(out_dir, name))  # a file the generator no longer writes must go
    r = subprocess.run([sys.executable, os.path.join(HERE, "dbcgen.py"), FIXTURE,
                        "--out-dir", out_dir] + OPTIONS)
    if r.returncode != 0:
        sys.exit(f"snapshot: dbcgen failed (exit {r.returncode})")


def generated_files(folder):
    return sorted(f for f in os.listdir(folder) if f.endswith(SUFFIXES)) \
        if os.path.isdir(folder) else []


def read_lines(path):
    with open(path, encoding="utf-8", newline="") as f:
        return f.readlines()


def check(work_dir):
    generate(work_dir)
    differences = 0
    for name in sorted(set(generated_files(SNAPSHOT_DIR)) | set(generated_files(work_dir))):
        old = os.path.join(SNAPSHOT_DIR, name)
        new = os.path.join(work_dir, name)
        if not os.path.exists(old) or not os.path.exists(new):
            differences += 1
            where = "the snapshot" if os.path.exists(old) else "the new output"
            print(f"FAIL snapshot: {name} is only in {where}")
            continue
        diff = list(difflib.unified_diff(read_lines(old), read_lines(new),
                                         f"snapshot/{name}", f"generated/{name}"))
        if diff:
            differences += 1
            print(f"FAIL snapshot: {name} differs from what dbcgen writes now:")
            sys.stdout.writelines(diff)
    if differences:
        print("If the change is intended: python3 tools/dbcgen/snapshot.py update, review the diff, "
              "commit it with the change.")
        return 1
    print(f"ok: {len(generated_files(work_dir))} files equal the snapshot ({SNAPSHOT_DIR})")
    return 0


def main(argv):
    if len(argv) == 2 and argv[0] == "check":
        return check(os.path.abspath(argv[1]))
    if len(argv) == 1 and argv[0] == "update":
        generate(SNAPSHOT_DIR)
        print(f"wrote {', '.join(generated_files(SNAPSHOT_DIR))} to {SNAPSHOT_DIR}; "
              "review the diff (git diff) before committing")
        return 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
