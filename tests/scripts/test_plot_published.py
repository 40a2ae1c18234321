#!/usr/bin/python3
"""scripts/plot --published on a fake sweep and a fake run folder with known results.csv: the
printed ours / published ratios equal a hand computation, only reached budgets are listed, the
PNG is written (and differs from the plot without --published); every row of
experiments/published/*.csv has all provenance columns filled; a CSV missing one is refused.
Runs at --time-scale K (config.ini, or a sweep's <algo>_ts<K> folder) get the published rows of
time scale K only, converted to our reward scale (× reward_divisor / K); the stored RLlib cells
and the finer-time 3M-equivalent cells equal the study's numbers. Ours is read by each row's rule:
the mean of the evaluations in (budget - W, budget] when its protocol says so (W read from the
text), else the value at the budget (interpolated off the evaluation grid); a window the rule
cannot read is refused; experiments/evidence_tables.py gives the same values for the same runs."""
import csv
import glob
import importlib.util
import os
import re
import statistics
import subprocess
import sys
import tempfile
from importlib.machinery import SourceFileLoader

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PLOT = os.path.join(ROOT, "scripts", "plot")
PUBLISHED = os.path.join(ROOT, "experiments", "published")
COLUMNS = ["env", "algo", "variant", "implementation", "source", "seeds", "protocol",
           "time_scale", "reward_divisor", "budget_steps", "return_mean", "return_spread",
           "spread_kind"]
fails = 0


def check(ok, what):
    global fails
    print(("ok: " if ok else "FAIL: ") + what)
    fails += 0 if ok else 1


def write_results(folder, points):
    """results.csv with (time_step, eval_return_mean) points; other columns as the trainer's."""
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "results.csv"), "w") as f:
        f.write("time_step,eval_return_mean,eval_return_std,eval_length_mean,wall_time_s,"
                "eval_action_msd,eval_action_hf_power,train_action_msd,train_action_hf_power\n")
        for step, ret in points:
            f.write(f"{step},{ret},1,1000,{step / 1000},0.1,0.2,nan,nan\n")


def published_rows():
    rows = []
    for path in sorted(glob.glob(os.path.join(PUBLISHED, "*.csv"))):
        rows += list(csv.DictReader(open(path, newline="")))
    return rows


def published(env, algo, budget, implementation):
    """(published mean on our reward scale, how ours is read: "at B" or "mean over (B - W, B]"
    from the row's protocol); algo `<a>_ts<K>` picks the rows of time scale K."""
    base, scale = (algo.rsplit("_ts", 1)[0], int(algo.rsplit("_ts", 1)[1])) if "_ts" in algo \
        else (algo, 1)
    for r in published_rows():
        if (r["env"], r["algo"], int(r["budget_steps"]), int(r["time_scale"])) == \
                (env, base, budget, scale) and \
                implementation in r["implementation"] + " / " + r["variant"]:
            window = re.search(r"\(budget - (\d+), budget\]", r["protocol"])
            rule = (f"mean over ({budget - int(window.group(1))}, {budget}]" if window
                    else f"at {budget}")
            return float(r["return_mean"]) * float(r["reward_divisor"]) / scale, rule
    raise KeyError((env, algo, budget, implementation))


# --- provenance: every row, every column
if not os.path.isdir(PUBLISHED) or not glob.glob(os.path.join(PUBLISHED, "*.csv")):
    check(False, f"no CSVs in {PUBLISHED}")
n_rows = 0
for path in sorted(glob.glob(os.path.join(PUBLISHED, "*.csv"))):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        check(reader.fieldnames == COLUMNS, f"{os.path.basename(path)} header is {COLUMNS}")
        for line, r in enumerate(reader, 2):
            n_rows += 1
            empty = [c for c in COLUMNS if not (r.get(c) or "").strip()]
            if empty:
                check(False, f"{path}:{line} empty {empty}")
            extra = r.get(None)
            if extra:
                check(False, f"{path}:{line} has extra fields {extra}")
            try:
                assert float(r["budget_steps"]) > 0 and float(r["return_spread"]) >= 0
                float(r["return_mean"])
            except (ValueError, AssertionError):
                check(False, f"{path}:{line} bad numbers")
            if r["env"] not in ("Ant", "HalfCheetah", "Hopper", "Walker2D"):
                check(False, f"{path}:{line} unknown env {r['env']}")
            # The authors' runner divides the reward by 3 at any K != 1, RLlib's by K.
            try:
                scale, divisor = int(r["time_scale"]), float(r["reward_divisor"])
                want = 1 if scale == 1 else 3 if r["algo"] in ("acer", "acerac") else scale
                ok = scale in (1, 3, 10) and divisor == want
            except ValueError:
                ok = False
            if not ok:
                check(False, f"{path}:{line} time_scale {r['time_scale']} with reward_divisor "
                             f"{r['reward_divisor']}")
# 40 ACERAC/ACER + 32 RLlib + 16 SB3 cells at time scale 1, 160 at time scales 3 and 10.
check(n_rows == 248, f"248 published rows with all provenance columns (found {n_rows})")


def cell(env, algo, scale, budget):
    """(mean, spread) of the one row of the ACERAC study (release or its RLlib baselines)."""
    hit = [r for r in published_rows() if (r["env"], r["algo"], int(r["time_scale"]),
                                           int(r["budget_steps"])) == (env, algo, scale, budget)
           and r["implementation"] in ("Ray RLlib", "authors' TF2 code")]
    return (int(hit[0]["return_mean"]), int(hit[0]["return_spread"])) if len(hit) == 1 else hit


# RLlib at 1M and 3M as published before (recomputed from the release's benchmark_results).
rllib = {("Ant", "sac"): [(2140, 202), (2762, 302)], ("Ant", "ppo"): [(1328, 224), (1835, 167)],
         ("HalfCheetah", "sac"): [(2023, 667), (2395, 836)],
         ("HalfCheetah", "ppo"): [(1414, 119), (1877, 98)],
         ("Hopper", "sac"): [(1800, 418), (2149, 241)], ("Hopper", "ppo"): [(1904, 92), (1912, 82)],
         ("Walker2D", "sac"): [(563, 162), (1534, 433)],
         ("Walker2D", "ppo"): [(1224, 318), (1748, 182)]}
bad = [(k, b, v, cell(*k, 1, b)) for k, vs in rllib.items()
       for b, v in zip((1000000, 3000000), vs) if cell(*k, 1, b) != v]
check(not bad, f"RLlib 1M / 3M cells as published: {bad}")
missing = [(k, b) for k in rllib for b in (250000, 500000) if not isinstance(cell(*k, 1, b), tuple)]
check(not missing, f"RLlib 0.25M and 0.5M cells present: {missing}")
# The study's own summary at the 3M-equivalent budget (3M x K env steps; returns as published).
study = {"Ant": [(2805, 228), (2825, 200), (1650, 169), (2139, 177),
                 (7288, 563), (8490, 387), (478, 510), (1095, 403)],
         "HalfCheetah": [(2605, 321), (1412, 728), (2010, 212), (1102, 361),
                         (3583, 2214), (3336, 332), (691, 276), (711, 94)],
         "Hopper": [(2792, 204), (2908, 373), (1921, 796), (860, 66),
                    (5818, 1788), (1270, 826), (936, 345), (996, 704)],
         "Walker2D": [(884, 68), (1013, 324), (1364, 134), (1054, 444),
                      (3105, 182), (2485, 601), (10, 4), (568, 200)]}
columns = [(3, "acerac"), (3, "acer"), (3, "sac"), (3, "ppo"),
           (10, "acerac"), (10, "acer"), (10, "sac"), (10, "ppo")]
bad = [(env, algo, k, v, cell(env, algo, k, 3000000 * k)) for env, vs in study.items()
       for (k, algo), v in zip(columns, vs) if cell(env, algo, k, 3000000 * k) != v]
check(not bad, f"finer-time 3M-equivalent cells equal the study's summary: {bad}")
budgets = sorted({int(r["budget_steps"]) // int(r["time_scale"]) for r in published_rows()
                  if r["time_scale"] != "1"})
check(budgets == [250000, 500000, 1000000, 2000000, 3000000],
      f"finer-time budgets are 0.25M-3M TS1-equivalent x K (found {budgets})")

tmp = tempfile.mkdtemp()
sweep = os.path.join(tmp, "sweep")
# Hopper acerac: seed0 evaluated on the budgets, seed1 every 300k (interpolated at 250k, 500k, 1M).
write_results(f"{sweep}/Hopper/acerac/seed0", [(0, 20), (250000, 900), (500000, 1500),
                                                (1000000, 1800)])
write_results(f"{sweep}/Hopper/acerac/seed1", [(0, 10), (300000, 610), (600000, 1210),
                                                (900000, 1510), (1200000, 2110)])
# Hopper sac reaches 1M, not 3M: RLlib and SB3 at 1M only. RLlib's rows are per-run means over
# (budget - 100000, budget]: at 250k and 500k that window holds no evaluation, so no row.
write_results(f"{sweep}/Hopper/sac/seed0", [(0, 15), (1000000, 2000)])
write_results(f"{sweep}/Hopper/sac/seed1", [(0, 15), (1000000, 1600)])
# Ant ppo reaches 2M (PyBullet id as folder name): RLlib 1M (not 250k, 500k: empty windows), SB3
# Gaussian and gSDE 2M.
write_results(f"{sweep}/AntBulletEnv-v0/ppo/seed0", [(0, 400), (1000000, 1200), (2000000, 2000)])
write_results(f"{sweep}/AntBulletEnv-v0/ppo/seed1", [(0, 400), (1000000, 1000), (2000000, 2400)])
# Time scale 3 (the sweep's acerac_ts3): the TS3 rows only, at 750k TS3 steps (0.25M x 3);
# the authors' TS3 reward is / 3 as ours, so the published number is unchanged. Those rows are
# window means over (budget - 300000, budget]: 500k and 700k, not the value at 750k (416.7).
write_results(f"{sweep}/Hopper/acerac_ts3/seed0", [(0, 10), (500000, 200), (700000, 400),
                                                    (1000000, 500)])
# Time scale 10 SAC (RLlib divides the TS10 reward by 10, as ours): 2.5M TS10 steps (0.25M x 10).
write_results(f"{sweep}/Hopper/sac_ts10/seed0", [(0, 10), (2500000, 600)])

expected = {  # (env, algo, budget, source) -> our per-seed returns, by hand
    ("Hopper", "acerac", 250000, "authors"): [900, 10 + (610 - 10) * 250 / 300],
    ("Hopper", "acerac", 500000, "authors"): [1500, 610 + (1210 - 610) * 200 / 300],
    ("Hopper", "acerac", 1000000, "authors"): [1800, 1510 + (2110 - 1510) * 100 / 300],
    ("Hopper", "acerac_ts3", 750000, "authors"): [(200 + 400) / 2],
    ("Hopper", "sac_ts10", 2500000, "RLlib"): [600],
    ("Hopper", "sac", 1000000, "RLlib"): [2000, 1600],
    ("Hopper", "sac", 1000000, "Stable-Baselines3"): [2000, 1600],
    ("AntBulletEnv-v0", "ppo", 1000000, "RLlib"): [1200, 1000],
    ("AntBulletEnv-v0", "ppo", 2000000, "Gaussian"): [2000, 2400],
    ("AntBulletEnv-v0", "ppo", 2000000, "gSDE"): [2000, 2400],
}


TABLE_ROW = re.compile(r"(\S+) +(\S+) +(\d+) +(\d+) +(\S+) ± (\S+) +(\S+) ± (\S+) +(\S+)  "
                       r"(?:(at \d+|mean over \(\d+, \d+\]) +)?(.*)")


def parse_table(text):
    """Rows of the ratio table: env algo budget seeds mean ± sd pub ± spread ratio, how ours was
    read ("at B" or "mean over (B - W, B]"; None from a table without that column), source..."""
    rows, on = [], False
    for line in text.splitlines():
        if line.startswith("ours / published"):
            on = True
            continue
        m = TABLE_ROW.fullmatch(line) if on else None
        if m:
            f = m.groups()
            rows.append({"env": f[0], "algo": f[1], "budget": int(f[2]), "seeds": int(f[3]),
                         "mean": float(f[4]), "sd": float(f[5]), "pub": float(f[6]),
                         "ratio": f[8], "rule": f[9], "source": f[10]})
    return rows


def compare(rows, expected, what):
    seen = set()
    for key, ours in expected.items():
        env, algo, budget, src = key
        hit = [r for r in rows if (r["env"], r["algo"], r["budget"]) == (env, algo, budget)
               and src in r["source"]]
        if len(hit) != 1:
            check(False, f"{what}: {key} printed {len(hit)} times")
            continue
        r = hit[0]
        seen.add(id(r))
        pub, rule = published("Ant" if env.startswith("Ant") else env, algo, budget, src)
        mean, sd = statistics.mean(ours), (statistics.stdev(ours) if len(ours) > 1 else 0.0)
        ok = (r["seeds"] == len(ours) and abs(r["mean"] - mean) < 0.06 and
              abs(r["sd"] - sd) < 0.06 and abs(r["pub"] - pub) < 0.06 and
              abs(float(r["ratio"]) - mean / pub) < 6e-4 and r["rule"] == rule)
        check(ok, f"{what}: {env} {algo} {budget} {src}: ours ({rule}) {mean:.1f} ± {sd:.1f} / "
                  f"published {pub:.0f} = {mean / pub:.3f} (printed ({r['rule']}) {r['mean']} ± "
                  f"{r['sd']} / {r['pub']} = {r['ratio']})")
    extra = [r for r in rows if id(r) not in seen]
    check(not extra, f"{what}: no other rows (unreached budgets, other algos) printed: {extra}")


def run(args):
    return subprocess.run([PLOT] + args, capture_output=True, text=True)


res = run([sweep, "--published", "--out", f"{tmp}/with"])
check(res.returncode == 0, f"plot --published exits 0 ({res.stderr.strip()[-300:]})")
print(res.stdout)
compare(parse_table(res.stdout), expected, "sweep")
png = f"{tmp}/with/learning_curves.png"
check(os.path.isfile(png) and open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n",
      "learning_curves.png written")
res0 = run([sweep, "--out", f"{tmp}/without"])
check(res0.returncode == 0 and "ours / published" not in res0.stdout,
      "without --published no ratio table")
check(os.path.isfile(f"{tmp}/without/learning_curves.png") and
      open(png, "rb").read() != open(f"{tmp}/without/learning_curves.png", "rb").read(),
      "published markers change the learning-curve image")

# One run folder: algo and env come from its config.ini.
single = f"{tmp}/run"
write_results(single, [(0, 5), (250000, 300), (500000, 700)])
with open(f"{single}/config.ini", "w") as f:
    f.write('# resolved\nalgo = "acer"\nenv = "Walker2D"\nsteps = 500000\n')
res = run([single, "--published"])
check(res.returncode == 0, "plot RUN --published exits 0")
compare(parse_table(res.stdout), {("Walker2D", "acer", 250000, "authors"): [300],
                                  ("Walker2D", "acer", 500000, "authors"): [700]}, "run")
check(os.path.isfile(f"{single}/learning_curves.png"), "run folder plot written")

# A run folder at --time-scale 10 (config.ini), through the plot module's published lookup: the
# authors' TS10 rows only (their reward / 3, ours / 10: published x 3/10), named acerac_ts10.
loader = SourceFileLoader("acerac_plot", PLOT)
plot = importlib.util.module_from_spec(importlib.util.spec_from_loader("acerac_plot", loader))
loader.exec_module(plot)
ts10 = f"{tmp}/run_ts10"
write_results(ts10, [(0, 40), (2500000, 1040), (5000000, 2040), (6000000, 2500)])
with open(f"{ts10}/config.ini", "w") as f:
    f.write('# resolved\nalgo = "acerac"\nenv = "Hopper"\nsteps = 6000000\ntime-scale = 10\n')
rows = plot.load_published(PUBLISHED)
got = plot.published_comparisons(plot.load_runs(ts10), rows)
csv_rows = {int(r["budget_steps"]): r for r in published_rows()
            if (r["env"], r["algo"], r["time_scale"]) == ("Hopper", "acerac", "10")}
check([(e, a, int(r["budget_steps"])) for e, a, r, _ in got] ==
      [("Hopper", "acerac_ts10", 2500000), ("Hopper", "acerac_ts10", 5000000)],
      "TS10 run: the TS10 rows at 2.5M and 5M steps only "
      f"({[(e, a, r['budget_steps']) for e, a, r, _ in got]})")
for _, _, r, ours in got:
    b = int(r["budget_steps"])
    pub = csv_rows.get(b)
    check(pub is not None and abs(r["return_mean"] - float(pub["return_mean"]) * 3 / 10) < 1e-9 and
          abs(r["return_spread"] - float(pub["return_spread"]) * 3 / 10) < 1e-9 and
          ours == [1040 if b == 2500000 else 2040],
          f"TS10 {b}: published {pub and pub['return_mean']} ± "
          f"{pub and pub['return_spread']} x 3/10 = "
          f"{r['return_mean']:.1f} ± {r['return_spread']:.1f}, ours {ours}")
# The same through the CLI's table.
res = run([ts10, "--published"])
compare(parse_table(res.stdout), {("Hopper", "acerac_ts10", 2500000, "authors"): [1040],
                                  ("Hopper", "acerac_ts10", 5000000, "authors"): [2040]},
        "ts10 run")
# A time-scale-1 run gets the time-scale-1 rows unconverted.
stored = {int(r["budget_steps"]): float(r["return_mean"]) for r in published_rows()
          if (r["env"], r["algo"], r["time_scale"]) == ("Walker2D", "acer", "1")}
got1 = plot.published_comparisons(plot.load_runs(single), rows)
check([(a, r["time_scale"], r["budget_steps"], r["return_mean"]) for _, a, r, _ in got1] ==
      [("acer", 1, b, stored[b]) for b in (250000, 500000)],
      "time-scale-1 run: the time-scale-1 rows, numbers as stored")

# --- the rule ours is read by: a window protocol's mean vs a point protocol's value at the budget.
# Two loose run folders (Hopper sac, config.ini) on a rising curve, evaluated off the budget's grid.
rule_dir = f"{tmp}/rule"
curve_a = [(s, (s / 1000) ** 2 / 50) for s in range(0, 270001, 30000)]
curve_b = [(s, 3 * s / 1000 + (100 if s // 20000 % 2 else 0)) for s in range(0, 260001, 20000)]
for name, points in (("a", curve_a), ("b", curve_b)):
    write_results(f"{rule_dir}/runs/{name}", points)
    with open(f"{rule_dir}/runs/{name}/config.ini", "w") as f:
        f.write(f'algo = "sac"\nenv = "Hopper"\nsteps = {points[-1][0]}\n')


def write_published(folder, name, rows):
    """A published CSV of (env, algo, implementation, protocol, budget, mean) rows."""
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for env, algo, implementation, protocol, budget, mean in rows:
            w.writerow([env, algo, "test variant", implementation, "this test", 5, protocol, 1, 1,
                        budget, mean, 50, "sample sd (n-1) across runs"])


WINDOW_100K = "PyBullet; per run the mean of the evaluations in (budget - 100000, budget]"
WINDOW_50K = "PyBullet; per run the mean of the evaluations in (budget - 50000, budget]"
POINT = "PyBullet; deterministic evaluation every 10000 steps"
write_published(f"{rule_dir}/pub", "rules.csv",
                [("Hopper", "sac", "Window Lab", WINDOW_100K, 250000, 1000),
                 ("Hopper", "sac", "Narrow Lab", WINDOW_50K, 240000, 1000),
                 ("Hopper", "sac", "Point Lab", POINT, 250000, 1000)])


def by_hand_window(points, lo, hi):
    total, n = 0.0, 0
    for step, value in points:
        if lo < step <= hi:
            total, n = total + value, n + 1
    return total / n


def by_hand_at(points, budget):
    """The value at budget, else on the line between the evaluations just before and after."""
    before = max(p for p in points if p[0] <= budget)
    after = min(p for p in points if p[0] >= budget)
    if before[0] == after[0]:
        return before[1]
    return before[1] + (after[1] - before[1]) * (budget - before[0]) / (after[0] - before[0])


rule_expected = {  # (source) -> (budget, per-seed values, rule printed)
    "Window Lab": (250000, [by_hand_window(c, 150000, 250000) for c in (curve_a, curve_b)],
                   "mean over (150000, 250000]"),
    "Narrow Lab": (240000, [by_hand_window(c, 190000, 240000) for c in (curve_a, curve_b)],
                   "mean over (190000, 240000]"),
    "Point Lab": (250000, [by_hand_at(c, 250000) for c in (curve_a, curve_b)], "at 250000"),
}
check(all(abs(statistics.mean(rule_expected[w][1]) - statistics.mean(rule_expected["Point Lab"][1]))
          > 10 for w in ("Window Lab", "Narrow Lab")),
      "the test's window means differ from the value at the budget (so the rule matters)")
res = run([f"{rule_dir}/runs", "--published", "--published-dir", f"{rule_dir}/pub",
           "--out", f"{rule_dir}/out"])
check(res.returncode == 0, f"plot --published on the rule runs exits 0 ({res.stderr.strip()})")
printed = parse_table(res.stdout)
for src, (budget, ours, rule) in rule_expected.items():
    hit = [r for r in printed if src in r["source"]]
    mean, sd = statistics.mean(ours), (statistics.stdev(ours) if len(ours) > 1 else 0.0)
    check(len(hit) == 1 and hit[0]["budget"] == budget and hit[0]["seeds"] == 2 and
          abs(hit[0]["mean"] - mean) < 0.06 and abs(hit[0]["sd"] - sd) < 0.06 and
          hit[0]["rule"] == rule,
          f"rule: {src} at {budget}: ours ({rule}) {mean:.1f} ± {sd:.1f}, printed {hit}")
check(len(printed) == len(rule_expected), f"rule: one row per published row ({len(printed)})")
# A window the rule cannot read stops plot with one line naming the CSV line (exit 2).
write_published(f"{rule_dir}/badpub", "bad.csv",
                [("Hopper", "sac", "Point Lab", POINT, 250000, 1000),
                 ("Hopper", "sac", "Vague Lab", "per run the mean over a trailing window of 100k "
                  "steps", 250000, 1000)])
res = run([f"{rule_dir}/runs", "--published", "--published-dir", f"{rule_dir}/badpub",
           "--out", f"{rule_dir}/badout"])
check(res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1 and
      "bad.csv:3:" in res.stderr and "window" in res.stderr,
      f"an unreadable window is refused in one line: {res.stderr.strip()}")

# experiments/evidence_tables.py gives the same per-seed values for the same runs and rows: its
# reading of each results.csv (experiments/comparison.py), and its printed table over the runs
# laid out as its evidence set.
sys.path.insert(0, os.path.join(ROOT, "experiments"))
import comparison  # noqa: E402
evidence_loader = SourceFileLoader("evidence_tables",
                                   os.path.join(ROOT, "experiments", "evidence_tables.py"))
evidence = importlib.util.module_from_spec(
    importlib.util.spec_from_loader("evidence_tables", evidence_loader))
evidence_loader.exec_module(evidence)
rule_rows = plot.load_published(f"{rule_dir}/pub")
same = []
for name in ("a", "b"):
    path = f"{rule_dir}/runs/{name}/results.csv"
    for row in rule_rows:
        ours_plot = plot.value_at(plot.read_results(path), row)
        ours_evidence = comparison.seed_values({0: path}, row["budget_steps"], row).get(0)
        same.append(ours_plot is not None and ours_plot == ours_evidence)
check(len(same) == 6 and all(same), f"evidence_tables' reading == plot.value_at on 6 cells: {same}")
try:
    comparison.seed_values({0: f"{rule_dir}/runs/a/results.csv"}, 250000,
                           {"protocol": "the mean over a trailing window of 100k steps"})
    refused = None
except comparison.TableError as e:
    refused = str(e)
check(refused is not None and "window" in refused,
      f"evidence_tables refuses an unreadable window too ({refused})")
for algo_set, algo in (("rllib", "sac"), ("noise-value", "acerac")):
    for seed, name in enumerate(("a", "b")):
        os.makedirs(f"{rule_dir}/evidence/{algo_set}/Hopper/{algo}/seed{seed}")
        subprocess.run(["cp", f"{rule_dir}/runs/{name}/results.csv",
                        f"{rule_dir}/evidence/{algo_set}/Hopper/{algo}/seed{seed}/"], check=True)
write_published(f"{rule_dir}/evpub", "rllib_baselines.csv",
                [("Hopper", "sac", "Window Lab", WINDOW_100K, 250000, 1000)])
write_published(f"{rule_dir}/evpub", "acerac_release.csv",
                [("Hopper", "acerac", "Point Lab", POINT, 250000, 1000)])
evidence.EVIDENCE, comparison.PUBLISHED = f"{rule_dir}/evidence", f"{rule_dir}/evpub"
evidence.REDUCED = f"{rule_dir}/no_reduced_runs"  # not the committed seed-0 runs
lines = evidence.table("Hopper", 250000).splitlines()
res = run([f"{rule_dir}/evidence", "--published", "--published-dir", f"{rule_dir}/evpub",
           "--out", f"{rule_dir}/evout"])
from_plot = {r["algo"]: r for r in parse_table(res.stdout)}
for label, algo, src in (("SAC (rllib set)", "rllib/sac", "Window Lab"),
                         ("ACERAC (noise-value critic)", "noise-value/acerac", "Point Lab")):
    ours = rule_expected[src][1]
    line = [l for l in lines if l.startswith(f"| {label} |")]
    cells = line[0].split("|") if line else ["", "", "", ""]
    mean = statistics.mean(ours)
    check(cells[2].strip().startswith(f"{mean:.0f} ± ") and
          cells[3].strip() == ", ".join(f"{v:.0f}" for v in ours) and
          algo in from_plot and abs(from_plot[algo]["mean"] - mean) < 0.06 and
          f"{from_plot[algo]['mean']:.0f}" == f"{mean:.0f}",
          f"evidence_tables and plot agree on {label} ({rule_expected[src][2]}): {mean:.1f}, "
          f"table {cells[2:4]}, plot {from_plot.get(algo, {}).get('mean')}")

# A published CSV with a column missing is refused with exit 2, naming the column.
bad = f"{tmp}/badpub"
os.makedirs(bad)
with open(f"{bad}/x.csv", "w") as f:
    f.write("env,algo,budget_steps,return_mean,return_spread\nHopper,sac,1000000,1,1\n")
res = run([sweep, "--published", "--published-dir", bad, "--out", f"{tmp}/bad"])
check(res.returncode == 2 and "missing column" in res.stderr and "provenance" not in res.stderr
      and "source" in res.stderr, f"CSV without provenance refused: {res.stderr.strip()}")

subprocess.run(["rm", "-rf", tmp])
print(f"{fails} failure(s)")
sys.exit(1 if fails else 0)
