#!/usr/bin/env python3
"""Prints the bold-attacker ablation table of docs/bold-attacker.md from the JSON documents
that docs/ablation/run.sh wrote (`python3 docs/ablation/table.py OUT`).

Per configuration (reference, reference with one switch off, hola's policy) and RQ figure:
miss rate = dangerous and undetected / dangerous; success = dangerous / attempts. The
reference rows aggregate like the public code's plots (mean of per-run rates, a run with no
dangerous attempt left out of the miss rate, k > T + 1 skipped); `off-aggregation` pools the
same runs over attempts, as hola does (and as the hola row does)."""
import json
import os
import sys

OUT = sys.argv[1] if len(sys.argv) > 1 else "/tmp/bold-ablation"
PAPER = {
    "RQ3 success, MIOT<15": "<10%",
    "RQ3 success, MIOT>25": "above avg.",
    "RQ4 miss k=1": "16%",
    "RQ4 miss k=1, no coobs": "80%",
    "RQ4 miss k=30": "~64%",
    "RQ4 miss k=30, no coobs": "~94%",
    "RQ5 miss k=41": "~60%",
    "RQ6 miss robust": "37%",
}
SETTING = {
    "RQ4 miss k=1": ("(1,1)", "co-observation"),
    "RQ4 miss k=1, no coobs": ("(1,1)", "localization"),
    "RQ4 miss k=30": ("(1,30)", "co-observation"),
    "RQ4 miss k=30, no coobs": ("(1,30)", "localization"),
    "RQ5 miss k=41": ("(1,41)", "co-observation"),
    "RQ6 miss robust": ("robust", "co-observation"),
}
RQ3_RUNS = [("(1,1)", "co-observation"), ("(1,30)", "co-observation"), ("(1,41)", "co-observation")]


def load(cfg):
    runs = {}
    d = os.path.join(OUT, cfg)
    if not os.path.isdir(d):
        return runs
    for f in sorted(os.listdir(d)):
        if not f.endswith(".json"):
            continue
        doc = json.load(open(os.path.join(d, f)))
        inst, sched, det = f[: -len(".json")].rsplit("_", 2)
        runs[(inst, sched, det)] = doc
    return runs


def outcomes(doc):
    """(dangerous, undetected, max inter-observation time) per scenario, either policy."""
    out = []
    for s in doc["scenarios"]:
        if "dangerous" in s:
            out.append((s["dangerous"], not s["detected"], s["max_inter_observation_time"]))
        else:
            out.append((s["reached"], s["detected_at"] is None, s["max_inter_observation"]))
    return out


def k_of(sched):
    return int(sched.strip("()").split(",")[1]) if sched.startswith("(") else None


def rate(runs, sched, det, per_run_mean):
    sel = [d for (i, s, t), d in runs.items() if s == sched and t == det]
    if per_run_mean:
        k = k_of(sched)
        sel = [d for d in sel if k is None or k <= d["makespan"] + 1]
        rates = []
        for d in sel:
            o = outcomes(d)
            dang = sum(1 for x in o if x[0])
            if dang:
                rates.append(sum(1 for x in o if x[0] and x[1]) / dang)
        return (sum(rates) / len(rates), len(rates)) if rates else (None, 0)
    o = [x for d in sel for x in outcomes(d)]
    dang = sum(1 for x in o if x[0])
    return ((sum(1 for x in o if x[0] and x[1]) / dang) if dang else None, len(sel))


def rq3(runs, lo, hi):
    o = [x for (i, s, t), d in runs.items() if (s, t) in RQ3_RUNS for x in outcomes(d)]
    sel = [x for x in o if lo <= x[2] < hi]
    return (sum(1 for x in sel if x[0]) / len(sel)) if sel else None


def pct(v):
    return "-" if v is None else f"{100 * v:.0f}%"


def row(name, runs, per_run_mean):
    cells = [pct(rq3(runs, 0, 15)), pct(rq3(runs, 26, 10**9))]
    for key in list(SETTING):
        sched, det = SETTING[key]
        v, n = rate(runs, sched, det, per_run_mean)
        cells.append(pct(v) if n else "(not run)")
    return f"| {name} | " + " | ".join(cells) + " |"


def main():
    cols = list(PAPER)
    print("| configuration | " + " | ".join(cols) + " |")
    print("|---|" + "---:|" * len(cols))
    print("| paper | " + " | ".join(PAPER[c] for c in cols) + " |")
    ref = load("reference")
    print(row("reference", ref, True))
    for cfg in sorted(os.listdir(OUT)):
        if cfg.startswith("off-"):
            runs = dict(ref)
            runs.update(load(cfg))  # a switch that was not run cannot change the run
            print(row(cfg, runs, True))
    print(row("off-aggregation", ref, False))
    print(row("hola (own policy)", load("hola"), False))


main()
