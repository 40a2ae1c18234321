#!/usr/bin/python3
"""experiments/evidence_tables.py against an independent reading of the committed runs: every
"ours" cell of the RLlib rows is the mean over seeds of each run's mean evaluation in
(150000, 250000] (RLlib's published protocol), and every ACERAC cell the evaluation at 250000;
scripts/plot --published prints the same values for the same runs."""
import csv
import glob
import os
import re
import subprocess
import sys
import tempfile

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
            check(line.split("|")[2].strip().startswith(want + " "), f"{env} {algo}: {want} in {line}")
            check((" ± " in line.split("|")[2]) == (len(per_seed) > 1),
                  f"{env} {algo}: a spread only over several seeds: {line}")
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

# scripts/plot --published reads the same committed runs by the same rule
# (scripts/published_rule.py): its ours (one decimal) rounds to the evidence table's (none).
labels = {"sac": "SAC (rllib set)", "ppo": "PPO (rllib set)",
          "acerac": "ACERAC (noise-value critic)"}
agreed = 0
with tempfile.TemporaryDirectory() as tmp:
    for folder in ("evidence/rllib", "reduced_scale/noise-value"):
        res = subprocess.run([os.path.join(ROOT, "scripts", "plot"),
                              os.path.join(ROOT, "experiments/results", folder), "--published",
                              "--out", tmp], capture_output=True, text=True)
        check(res.returncode == 0, f"plot --published {folder} exits 0 ({res.stderr.strip()})")
        for line in res.stdout.splitlines():
            f = line.split()
            if len(f) > 11 and f[1] in labels and f[2] == "250000" and f[5] == "±" and \
                    ("Ray RLlib" in line or "authors' TF2 code" in line):
                row = next(l for l in tables[f[0]].splitlines()
                           if l.startswith(f"| {labels[f[1]]} |"))
                ours = row.split("|")[2].strip().split(" ")[0]
                check(abs(float(f[4]) - float(ours)) <= 0.55,
                      f"plot and evidence_tables agree on {f[0]} {f[1]}: {f[4]} ~ {ours}")
                agreed += 1
check(agreed >= 4, f"{agreed} cells of plot and evidence_tables compared")

# The ranking: ours is the order of the tables' "ours" means; the published orders are those of
# the CSVs' numbers (noise-value ACERAC, ACER, RLlib SAC and PPO), read here independently.
short = {"ACERAC (value critic, the paper's)": "ACERAC", "ACERAC (noise-value critic)": "ACERAC-nv",
         "ACER": "ACER", "SAC (rllib set)": "SAC", "PPO (rllib set)": "PPO", "TD3": "TD3"}
ranking = {l.split("|")[1].strip(): [c.strip() for c in l.split("|")[2:6]]
           for l in out.split("**Ranking**", 1)[1].split("\n\n**", 1)[0].splitlines()
           if l.startswith("| ") and
           not l.startswith("| env")}
check(sorted(ranking) == sorted(tables), f"a ranking row per env: {sorted(ranking)}")
published = {}
for name, algo in (("acerac_release", "acerac"), ("acerac_release", "acer"),
                   ("rllib_baselines", "sac"), ("rllib_baselines", "ppo")):
    with open(os.path.join(ROOT, "experiments", "published", name + ".csv")) as f:
        for r in csv.DictReader(f):
            if r["algo"] == algo and r["time_scale"] == "1":
                published[(r["env"], algo, int(float(r["budget_steps"])))] = float(r["return_mean"])
names = {"acerac": "ACERAC-nv", "acer": "ACER", "sac": "SAC", "ppo": "PPO"}
for env, text in tables.items():
    means = {}
    for line in text.splitlines():
        cols = [c.strip() for c in line.split("|")]
        if len(cols) > 3 and cols[1] in short and cols[2] != "not run yet":
            means[f"{short[cols[1]]} ({cols[2].split('(')[-1].rstrip(')')})"] = \
                float(cols[2].split(" ")[0])
    want = " > ".join(sorted(means, key=lambda k: -means[k]))
    check(ranking[env][0] == want, f"{env}: our order {ranking[env][0]} is the tables' {want}")
    for column, budget in ((1, 250000), (2, 3000000)):
        pub = {names[a]: v for (e, a, b), v in published.items() if e == env and b == budget}
        want = " > ".join(sorted(pub, key=lambda k: -pub[k]))
        check(ranking[env][column] == want, f"{env} published at {budget}: {ranking[env][column]}"
              f" is the CSVs' {want}")

# PPO at 3M: a row per env and budget (1M, 3M), the published cell RLlib's number at that budget.
ppo_rows = [l.split("|") for l in out.split("**PPO at 3M steps**", 1)[1].splitlines()
            if l.startswith("| ") and not l.startswith("| env")]
check(len(ppo_rows) == 8 and all(
    r[5].strip().startswith(f"{published[(r[1].strip(), 'ppo', int(float(r[2].strip()[:-1]) * 1e6))]:.0f} ")
    for r in ppo_rows), f"the PPO 3M table's published cells are RLlib's: {ppo_rows[:2]}")

# An explanation kept for a cell that is no longer outside the published ± 2 sd stops the script.
from importlib.machinery import SourceFileLoader  # noqa: E402
sys.path.insert(0, os.path.join(ROOT, "experiments"))
tables_module = SourceFileLoader(
    "evidence_tables", os.path.join(ROOT, "experiments", "evidence_tables.py")).load_module()
inside = next((env, label) for env, text in tables.items() for label in ("PPO (rllib set)",)
              for line in text.splitlines() if line.startswith(f"| {label} |") and
              "outside" not in line and "not run yet" not in line)
tables_module.EXPLAINED[inside] = "stale"
try:
    tables_module.table(inside[0], 250000)
    check(False, f"a stale explanation of {inside} is refused")
except tables_module.comparison.TableError as e:
    check(f"{inside[0]} / {inside[1]}" in str(e), f"a stale explanation of {inside} is refused ({e})")
del tables_module.EXPLAINED[inside]

# A 3M-table explanation keyed with a budget marks that budget's row only.
outside_3m = next(r[1].strip() for r in ppo_rows if "outside" in r[7] and r[2].strip() == "1M")
key = (outside_3m, tables_module.PPO_3M[0], 1000000)
tables_module.EXPLAINED[key] = "one budget"
rows_3m = [l for l in tables_module.ppo_3m_table().splitlines() if l.startswith(f"| {outside_3m} |")]
check(len(rows_3m) == 2 and "one budget" in rows_3m[0] and "one budget" not in rows_3m[1],
      f"an explanation keyed with 1M marks only {outside_3m}'s 1M row: {rows_3m}")
del tables_module.EXPLAINED[key]

# experiments/results/README.md's block is the script's output for the committed data; --write
# replaces only the block, and refuses a file without one.
readme = os.path.join(ROOT, "experiments", "results", "README.md")
text = open(readme).read()
block = text.split("<!-- evidence tables -->\n", 1)[1].split("\n<!-- end evidence tables -->")[0]
check(block == out.rstrip("\n"), "experiments/results/README.md holds the current tables "
      "(run experiments/evidence_tables.py --write experiments/results/README.md)")
with tempfile.TemporaryDirectory() as tmp:
    copy = os.path.join(tmp, "README.md")
    open(copy, "w").write(text.replace(block, "stale"))
    subprocess.run([sys.executable, os.path.join(ROOT, "experiments", "evidence_tables.py"),
                    "--write", copy], check=True, capture_output=True)
    check(open(copy).read() == text, "--write restores the block and leaves the rest as it was")
    open(copy, "w").write("no block here\n")
    res = subprocess.run([sys.executable, os.path.join(ROOT, "experiments", "evidence_tables.py"),
                          "--write", copy], capture_output=True, text=True)
    check(res.returncode != 0 and "block" in res.stderr and open(copy).read() == "no block here\n",
          "--write refuses a file without the block, leaving it as it was")
sys.exit(check.exit_code())
