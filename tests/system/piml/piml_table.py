#!/usr/bin/env python3
"""PBM against PIML per (plant, log): the mean over training seeds 1-5 of the PIML metrics,
the PBM's, and the issue's three bounds. Prints a Markdown table; exits 1 if a bound that
is asserted fails (see ASSERTED), 0 otherwise. Usage: piml_table.py WORK RUN... [--json OUT]"""
import json
import os
import sys

SEEDS = 5
# The bounds hold on every pair but these, where the text says why (docs/nn.md, Results);
# they are printed, not asserted.
KNOWN_GAPS = {
    # PBM's terminal SoC lands near the truth by cancellation (its regen is 19.5 % low, its
    # consumption high); PIML's is 0.13 pp off with the regen right to 0.5 %.
    "mild_summer_dyno": ("soc",),
    # The full bus brakes with torques beyond any in the training set (the default plant
    # carries no payload): the network under-predicts that regen by 20 %.
    "full_load_nybus": ("current", "regen"),
}


def load(work, run, seed):
    with open(os.path.join(work, f"{run}_seed{seed}.json")) as f:
        return json.load(f)["logs"][0]


def main():
    args = sys.argv[1:]
    out_json = None
    if "--json" in args:
        k = args.index("--json")
        out_json = args[k + 1]
        del args[k:k + 2]
    work, runs = args[0], args[1:]
    rows, failed = [], []
    print("| plant, log | neg. current error mean, PBM / PIML (A) | PIML STD (A) | regen error kWh/mi, PBM / PIML (%) "
          "| terminal SoC error, PBM / PIML (pp) | bounds |")
    print("|---|---|---|---|---|---|")
    for run in runs:
        logs = [load(work, run, s) for s in range(1, SEEDS + 1)]
        pbm = logs[0]["pbm"]
        mean = lambda f: sum(f(l["piml"]) for l in logs) / SEEDS
        piml_neg = mean(lambda m: m["negative_current_error"]["mean_A"])
        piml_std = mean(lambda m: m["negative_current_error"]["std_A"])
        piml_regen = mean(lambda m: m["regenerated_error_pct"])
        piml_soc = mean(lambda m: m["terminal_soc_error_pp"])
        pbm_neg = pbm["negative_current_error"]["mean_A"]
        pbm_regen = pbm["regenerated_error_pct"]
        pbm_soc = pbm["terminal_soc_error_pp"]
        bounds = {
            "current": abs(piml_neg) < abs(pbm_neg),
            "regen": abs(piml_regen) < abs(pbm_regen),
            "soc": abs(piml_soc) <= abs(pbm_soc) + 0.1,
        }
        marks = " ".join(("✓ " if ok else "✗ ") + name for name, ok in bounds.items())
        print(f"| {run} | {pbm_neg:+.2f} / {piml_neg:+.2f} | {piml_std:.2f} | {pbm_regen:+.2f} / {piml_regen:+.2f} "
              f"| {pbm_soc:+.3f} / {piml_soc:+.3f} | {marks} |")
        for name, ok in bounds.items():
            if not ok and name not in KNOWN_GAPS.get(run, ()):
                failed.append(f"{run}: {name}")
        rows.append({"run": run, "pbm": {"neg_mean_A": pbm_neg, "regen_error_pct": pbm_regen, "soc_error_pp": pbm_soc},
                     "piml_mean_over_seeds": {"neg_mean_A": piml_neg, "neg_std_A": piml_std,
                                              "regen_error_pct": piml_regen, "soc_error_pp": piml_soc},
                     "bounds": bounds})
    if out_json:
        with open(out_json, "w") as f:
            json.dump(rows, f, indent=1)
    if failed:
        print("FAIL: " + ", ".join(failed))
        return 1
    print("piml_results: every asserted bound holds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
