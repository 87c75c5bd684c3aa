#!/usr/bin/env python3
"""Checks a busrange report folder (busrange report, busrange demo), independently of the code
that wrote it:
  - every figure is a valid PNG (signature, IHDR, IEND) of the stated size;
  - every data file a figure's gnuplot script reads exists and has data rows;
  - index.html links and embeds only files that exist;
  - every number of report.md's tables is evaluate.json's value, printed in the table's format;
  - PBM and PIML predicted currents are the same on every traction tick (the model's
    acceleration >= 0 on a level road: the wheel force is >= 0) and differ on some regen tick:
    the network touches regen only. The same: bit for bit while the two runs' SoC is the same;
    within 1 mA + 1e-6 relative once they part, which they do by micro-percent where a current
    dropout made the app count its model current (a network that touched traction would move it
    by amperes).
Usage: check_report.py REPORT_DIR [--evaluate-json FILE]  (FILE: busrange evaluate --json of
the same logs, which must equal the report's evaluate.json)
"""
import html.parser
import json
import os
import re
import struct
import sys

WIDTH, HEIGHT = 960, 540


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def check_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(path + ": not a PNG")
    length, kind = struct.unpack(">I4s", data[8:16])
    if kind != b"IHDR" or length != 13:
        fail(path + ": no IHDR first")
    w, h = struct.unpack(">II", data[16:24])
    if (w, h) != (WIDTH, HEIGHT):
        fail("%s: %dx%d, expected %dx%d" % (path, w, h, WIDTH, HEIGHT))
    if data[-8:-4] != b"IEND":
        fail(path + ": truncated (no IEND)")


def check_data_files(folder, script):
    text = open(os.path.join(folder, script)).read()
    names = set(re.findall(r"'([^']+\.dat)'", text))
    if not names:
        fail(script + ": reads no data file")
    for name in names:
        path = os.path.join(folder, name)
        if not os.path.isfile(path):
            fail(script + " reads " + name + ", which is not there")
        rows = [l for l in open(path) if l.strip() and not l.startswith("#")]
        if not rows:
            fail(name + ": no data rows")


class Links(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.targets = []

    def handle_starttag(self, tag, attrs):
        for k, v in attrs:
            if k in ("href", "src"):
                self.targets.append(v)


def json_value(model, key):
    v = model
    for part in key.split("."):
        if not isinstance(v, dict) or part not in v:
            return None
        v = v[part]
    return v


def check_tables(folder, evaluation):
    """report.md: '## NAME' sections with '| label | PBM | PIML | `key` |' rows."""
    rows_by_log = {os.path.basename(r["log"]): r for r in evaluation["logs"]}
    md = open(os.path.join(folder, "report.md")).read()
    checked = 0
    for section in md.split("\n## ")[1:]:
        lines = section.splitlines()
        source = lines[2] if len(lines) > 2 else ""
        log = next((r for name, r in rows_by_log.items() if source.startswith(r["log"])), None)
        if log is None:
            continue  # the network section
        for line in lines:
            m = re.match(r"\| (.+?) \| (\S+) \| (\S+) \| `([\w.]+)` \|$", line)
            if not m:
                continue
            for model, cell in (("pbm", m.group(2)), ("piml", m.group(3))):
                v = json_value(log[model], m.group(4))
                if cell == "n/a":
                    if v is not None:
                        fail("%s %s %s: n/a in report.md, %r in the JSON" % (log["log"], model, m.group(4), v))
                    continue
                if v is None:
                    fail("%s %s %s: %s in report.md, absent from the JSON" % (log["log"], model, m.group(4), cell))
                decimals = len(cell.split(".")[1]) if "." in cell else 0
                try:
                    number = float(cell)
                except ValueError:
                    fail("%s %s %s: %r in report.md is no number" % (log["log"], model, m.group(4), cell))
                if abs(number - v) > 0.5 * 10 ** -decimals + 1e-12:
                    fail("%s %s %s: %s in report.md, %r in the JSON" % (log["log"], model, m.group(4), cell, v))
                checked += 1
    if checked < 10:
        fail("report.md: only %d table values found" % checked)
    return checked


def check_traction(folder):
    traces = [f for f in os.listdir(folder) if f.endswith(".traces.dat")]
    if not traces:
        fail("no traces")
    differ = 0
    traction = 0
    exact = 0
    for name in traces:
        with open(os.path.join(folder, name)) as f:
            header = f.readline().lstrip("#").strip().split("\t")
            col = {c: i for i, c in enumerate(header)}
            for line in f:
                v = line.rstrip("\n").split("\t")
                pbm, piml, accel, speed = (v[col[c]] for c in ("pbm_A", "piml_A", "accel_m_s2", "speed_m_s"))
                if not pbm or not piml or not accel or not speed:
                    continue
                if float(accel) >= 0:  # a level road (the demo's routes): the wheel force is >= 0
                    traction += 1
                    exact += pbm == piml
                    if abs(float(pbm) - float(piml)) > 1e-3 + 1e-6 * abs(float(pbm)):
                        fail("%s: PBM %s A and PIML %s A differ on a traction tick (a %s m/s^2, v %s m/s)"
                             % (name, pbm, piml, accel, speed))
                elif pbm != piml:
                    differ += 1
    if traction < 1000 or differ < 100:
        fail("traction ticks %d, regen ticks where the network changed the current %d: too few to tell"
             % (traction, differ))
    if exact < 0.5 * traction:
        fail("only %d of %d traction ticks with bit-identical PBM and PIML currents" % (exact, traction))
    return traction, differ, exact


def main():
    if len(sys.argv) < 2:
        fail(__doc__)
    folder = sys.argv[1]
    pngs = sorted(f for f in os.listdir(folder) if f.endswith(".png"))
    scripts = sorted(f for f in os.listdir(folder) if f.endswith(".gp"))
    if len(pngs) < 6 or len(pngs) != len(scripts):
        fail("%d figures and %d scripts" % (len(pngs), len(scripts)))
    for p in pngs:
        check_png(os.path.join(folder, p))
        if p[:-4] + ".gp" not in scripts:
            fail(p + ": no script beside it")
    for s in scripts:
        check_data_files(folder, s)
    parser = Links()
    parser.feed(open(os.path.join(folder, "index.html")).read())
    if len(parser.targets) < len(pngs):
        fail("index.html embeds %d files for %d figures" % (len(parser.targets), len(pngs)))
    for t in parser.targets:
        if "://" in t or t.startswith("/") or not os.path.isfile(os.path.join(folder, t)):
            fail("index.html links " + t + ", which is not a file of the folder")
    for p in pngs:
        if p not in parser.targets:
            fail("index.html does not show " + p)
    evaluation = json.load(open(os.path.join(folder, "evaluate.json")))
    if "--evaluate-json" in sys.argv:
        other = json.load(open(sys.argv[sys.argv.index("--evaluate-json") + 1]))
        for row in other["logs"]:
            mine = next((r for r in evaluation["logs"] if r["log"] == row["log"]), None)
            if mine != row:
                fail(row["log"] + ": busrange evaluate --json and the report's evaluate.json differ")
    checked = check_tables(folder, evaluation)
    traction, differ, exact = check_traction(folder)
    print("report ok: %d figures, %d table values equal to the JSON, %d traction ticks with PBM = PIML "
          "(%d bit for bit), %d regen ticks changed by the network" % (len(pngs), checked, traction, exact, differ))


if __name__ == "__main__":
    main()
