#!/usr/bin/python3
"""experiments/evidence_tables.py against an independent reading of the committed runs: every
"ours" cell of the RLlib rows is the mean over seeds of each run's mean evaluation in
(150000, 250000] (RLlib's published protocol), and every ACERAC cell the evaluation at 250000."""
import csv
import glob
import os
import re
import subprocess
import sys

from script_checks import ROOT, Checks

check = Checks()


def rows(path):
    with open(path) as f:
        return [(int(float(r["time_step"])), float(r["eval_return_mean"]))
                for r in csv.DictReader(f)]


out = subprocess.run([sys.executable, os.path.join(ROOT, "experiments", "evidence_tables.py")],
                     capture_output=True, text=True, check=True).stdout
tables = {m.group(1): m.group(2) for m in re.finditer(r"\*\*(\w+)\*\* at .*?\n\n(.*?)(?=\n\n|\Z)",
                                                        out, re.S)}
check(sorted(tables) == ["Ant", "HalfCheetah", "Hopper", "Walker2D"], f"one table per env: {sorted(tables)}")
cells = 0
for env, text in tables.items():
    for algo, label in (("sac", "SAC (rllib set)"), ("ppo", "PPO (rllib set)")):
        paths = sorted(glob.glob(os.path.join(ROOT, "experiments/results/evidence/rllib", env,
                                              algo, "seed*", "results.csv")))
        per_seed = []
        for p in paths:
            r = rows(p)
            if r[-1][0] >= 250000:
                inside = [v for s, v in r if 150000 < s <= 250000]
                per_seed.append(sum(inside) / len(inside))
        line = next(l for l in text.splitlines() if l.startswith(f"| {label} |"))
        if per_seed:
            want = f"{sum(per_seed) / len(per_seed):.0f}"
            check(line.split("|")[2].strip().startswith(want + " ±"), f"{env} {algo}: {want} in {line}")
            cells += 1
    path = os.path.join(ROOT, "experiments/results/reduced_scale/noise-value", env, "acerac",
                        "seed0", "results.csv")
    if os.path.isfile(path):
        want = f"{dict(rows(path))[250000]:.0f}"
        line = next(l for l in text.splitlines() if l.startswith("| ACERAC (noise-value critic) |"))
        check(f"| {want} |" in line or line.split("|")[3].strip().startswith(want),
              f"{env} acerac noise-value seed 0: {want} in {line}")
        cells += 1
check(cells >= 4, f"{cells} cells compared")
sys.exit(check.exit_code())
