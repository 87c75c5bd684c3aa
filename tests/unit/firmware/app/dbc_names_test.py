#!/usr/bin/env python3
"""ctest dbc_comments_name_real_functions: every "Handler: f (file)" and "Made by: f (file)" in a
message comment of dbc/busrange.dbc names a function that file defines, and every message of the
Estimator has one: the inputs their on_<Message> handler, the Est_* outputs their make_est_*.
(dbcgen checks that a named handler is the on_<Message> its dispatcher calls, and the compiler
that it exists; this checks the file and the outputs, which no compiler sees.)

Usage: dbc_names_test.py REPO_ROOT
"""

import os
import re
import sys

COMMENT = re.compile(r'^CM_ BO_ (\d+) "(.*)";\s*$', re.M)
MESSAGE = re.compile(r"^BO_ (\d+) (\w+): \d+ (\w+)", re.M)
NAMED = re.compile(r"\b(Handler|Made by): (\w+) \(([\w/.]+)\)")


def main(root):
    with open(os.path.join(root, "dbc", "busrange.dbc"), encoding="utf-8") as f:
        dbc = f.read()
    comments = {raw_id: text for raw_id, text in COMMENT.findall(dbc)}
    failures = 0
    for raw_id, name, sender in MESSAGE.findall(dbc):
        found = NAMED.findall(comments.get(raw_id, ""))
        kind = "Made by" if sender == "Estimator" else "Handler"
        if not any(k == kind for k, _, _ in found):
            print(f"FAIL {name}: its comment does not say '{kind}: <function> (<file>)'")
            failures += 1
        for k, function, path in found:
            try:
                with open(os.path.join(root, path), encoding="utf-8") as f:
                    source = f.read()
            except OSError:
                print(f"FAIL {name}: {k} names {path}, which does not exist")
                failures += 1
                continue
            if not re.search(rf"\b{function}\(", source):
                print(f"FAIL {name}: {k} names {function}, which {path} does not have")
                failures += 1
            else:
                print(f"ok   {name}: {k} {function} ({path})")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
