#!/usr/bin/python3
"""The plant-variant table of docs/firmware.md from variant_figures.sh's JSON lines.

Usage: variant_table.py BEFORE.jsonl AFTER.jsonl
Per variant (the run name without _seedN): over the seeds, the range of max |range error|
(from 10 % of the distance, % of the true total), of band coverage and of max |SoC error|,
before and after, as a Markdown table.
"""
import json
import re
import sys


def load(path):
    runs = {}
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line.startswith("{"):
                continue
            r = json.loads(line)
            variant = re.sub(r"_seed\d+$", "", r["name"])
            runs.setdefault(variant, []).append(r)
    return runs


def span(values, fmt, unit):
    lo, hi = fmt.format(min(values)), fmt.format(max(values))
    return (lo if lo == hi else lo + "-" + hi) + " " + unit


def cells(runs):
    if not runs:
        return ["", "", ""]
    return [span([r["max_range_error_pct"] for r in runs], "{:.1f}", "%"),
            span([100 * r["band_coverage"] for r in runs], "{:.0f}", "%"),
            span([r["max_soc_error_pp"] for r in runs], "{:.1f}", "pp")]


def main(before_path, after_path):
    before, after = load(before_path), load(after_path)
    print("| plant variant | seeds | max range error before / after (bound 5 %) | band coverage before / after "
          "(bound 80 %) | max SoC error before / after |")
    print("|---|---|---|---|---|")
    for variant in sorted(set(before) | set(after)):
        b, a = cells(before.get(variant, [])), cells(after.get(variant, []))
        seeds = sorted({r["seed"] for r in before.get(variant, []) + after.get(variant, [])})
        print(f"| {variant} | {', '.join(map(str, seeds))} | {b[0]} / {a[0]} | {b[1]} / {a[1]} | {b[2]} / {a[2]} |")


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
