#!/usr/bin/python3
"""The paper's comparison at 250k steps from the committed evidence runs: per env, a markdown table
of every algorithm's return (ours: mean ± sd over the seeds that finished, and each seed's value)
next to the published one at 0.25M steps (mean ± its spread), the ratio, and a mark when ours
lies outside the published mean ± 2 spreads (the cells: experiments/comparison.py); then the
algorithms' order per env, ours next to the published one at the same budget, at 3M, and the
paper's (docs/acerac.md#what-a-250k-budget-can-test); then PPO's full-budget runs (ppo_3m/)
against RLlib's 1M and 3M points.

Our value per seed is computed as the published number was, by the rule scripts/plot --published
uses too (scripts/published_rule.py): when the published row's protocol says "the mean of the
evaluations in (budget - W, budget]" (RLlib's baselines), the mean of our evaluations in that
window; otherwise the evaluation at the budget (interpolated between the two around it when
none falls on it).

  experiments/evidence_tables.py                 # print the tables
  experiments/evidence_tables.py --budget 500000 # another budget (the 3M PPO runs)
  experiments/evidence_tables.py --write experiments/results/README.md
      # replace the block between the file's "<!-- evidence tables -->" and
      # "<!-- end evidence tables -->" lines with the tables (a test checks that it is current)
"""
import argparse
import os
import sys

import comparison  # the cells every results table shares (experiments/comparison.py)

ROOT = comparison.ROOT
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import marked_block  # noqa: E402  (the README's generated block)
EVIDENCE = os.path.join(ROOT, "experiments", "results", "evidence")
REDUCED = os.path.join(ROOT, "experiments", "results", "reduced_scale")
ENVS = ["Ant", "HalfCheetah", "Hopper", "Walker2D"]
# (row label, evidence set, algo, the committed seed-0 folder it may fall back on, published file,
#  published algo, note when the published variant differs from ours)
ROWS = [
    ("ACERAC (value critic, the paper's)", "defaults", "acerac", "value", "acerac_release",
     "acerac", "published: the later noise-value critic"),
    ("ACERAC (noise-value critic)", "noise-value", "acerac", "noise-value", "acerac_release",
     "acerac", ""),
    ("ACER", "defaults", "acer", None, "acerac_release", "acer", ""),
    ("SAC (rllib set)", "rllib", "sac", None, "rllib_baselines", "sac", ""),
    ("PPO (rllib set)", "rllib", "ppo", None, "rllib_baselines", "ppo", ""),
    ("TD3", "defaults", "td3", None, None, None, "no published 0.25M point"),
]


def seed_runs(set_name, env, algo, reduced):
    """{seed: results.csv path}: the evidence set's runs, and the reduced-scale seed 0."""
    runs = comparison.seed_runs(os.path.join(EVIDENCE, set_name, env, algo))
    if reduced:
        path = os.path.join(REDUCED, reduced, env, algo, "seed0", "results.csv")
        if 0 not in runs and os.path.isfile(path):
            runs[0] = path
    return runs


def cells(env, budget, row):
    """One row's cells at `budget`: ours (mean ± sd, seeds), each seed, published, ratio, mark."""
    label, set_name, algo, reduced, file, pub_algo, note = row
    pub = comparison.published_row(file, pub_algo, env, budget)
    per_seed = comparison.seed_values(seed_runs(set_name, env, algo, reduced), budget, pub)
    explanation = EXPLAINED.get((env, label, budget), EXPLAINED.get((env, label)))
    return comparison.cells(per_seed, pub, f"{env} / {label} at {budget / 1e6:g}M", explanation,
                            note)


def table(env, budget):
    lines = [f"**{env}** at {budget / 1e6:g}M steps", "",
             "| algorithm | ours (mean ± sd, seeds) | each seed | published | ratio | |",
             "|---|---|---|---|---|---|"]
    for row in ROWS:
        lines.append(f"| {row[0]} | " + " | ".join(cells(env, budget, row)) + " |")
    return "\n".join(lines)


# PPO at the full published budget (part 2 of the evidence), against RLlib's 1M and 3M points.
PPO_3M = ("PPO (rllib set, 3M runs)", "ppo_3m", "ppo", None, "rllib_baselines", "ppo", "")


def ppo_3m_table():
    lines = ["**PPO at 3M steps** (`ppo_3m/`, seeds 0-4), against RLlib's points at 1M and 3M", "",
             "| env | budget | ours (mean ± sd, seeds) | each seed | published | ratio | |",
             "|---|---|---|---|---|---|---|"]
    for env in ENVS:
        for budget in (1000000, 3000000):
            lines.append(f"| {env} | {budget / 1e6:g}M | " +
                         " | ".join(cells(env, budget, PPO_3M)) + " |")
    return "\n".join(lines)


# Why a cell lies outside the published mean ± 2 sd, once enough seeds say it is no seed luck;
# keyed by (env, row label), or (env, row label, budget) for one budget of the 3M table. An
# explanation of a cell that is no longer outside stops the script.
# One setting of the published SAC runs explains the same gap on two envs.
SAC_UNTRAINED_LAYERS = (
    "setting: the published runs' SAC read the observations through a random network it never "
    "trained (RLlib's state preprocessor, switched on by the runs' custom model and left out of "
    "both optimisers; RLlib's issue 10765, fixed in 2021), ours trains every layer; the likeliest "
    "reason, its size not measured yet (docs/baselines.md#sac-as-rllib-ran-it)")
EXPLAINED = {
    ("Ant", "SAC (rllib set)"): SAC_UNTRAINED_LAYERS,
    ("Walker2D", "SAC (rllib set)"):
        "setting: the set bootstraps at falls as the published runs did (RLlib's no_done_at_end), "
        "so a fall costs one step's reward and diving forward pays: evaluations of 11 steps from "
        "50k on; without it (experiments/results/ablations/sac_walker_no_termination_bootstrap) "
        "seed 0 scores 602 at 100k (episodes of 717 steps) where this run had 2; the published "
        "runs fail too (116), their slower learner (docs/baselines.md#sac-as-rllib-ran-it) "
        "perhaps not yet at the dive",
    ("Hopper", "SAC (rllib set)"): SAC_UNTRAINED_LAYERS,
    ("Ant", "PPO (rllib set)"):
        "all 3 seeds above (879-931): not seed luck; the one known difference from the published "
        "runs is their unpublished custom model (docs/baselines.md#ppo-as-rllib-ran-it)",
    ("Hopper", "PPO (rllib set, 3M runs)", 1000000):
        "bimodal over the seeds: 3 of 5 stand still from 0.3-0.5M on (940-1015, the alive bonus; "
        "their std 0.03-0.06 at 1M against the hoppers' 0.15-0.17), 2 hop (2679, 2767), where "
        "RLlib's 5 are all near 1900; not RLlib's sampled evaluation (our sampled training "
        "returns are 2-10 % below these), and the one known difference is RLlib's unpublished "
        "custom model (docs/baselines.md#ppo-as-rllib-ran-it). At 3M the mean of the two modes "
        "is inside",
    ("Walker2D", "PPO (rllib set, 3M runs)", 3000000):
        "bimodal over the seeds, as Hopper: seeds 0, 1 and 3 stand still from 0.5M on "
        "(evaluations of 1000 steps near the alive bonus; std 0.10-0.14 at 3M), seed 2 stood "
        "until 0.75M, then "
        "walked (1774, RLlib's level), where RLlib's 5 all walk; on seed 0 to 1M neither RLlib "
        "0.8's time-limit "
        "ends counted as terminal (853, std 0.44) nor a state-independent std (958) makes it "
        "walk (experiments/results/ablations/ppo_walker_*); the one known difference left is "
        "RLlib's unpublished custom model (docs/baselines.md#ppo-as-rllib-ran-it)",
}
# Short names for the ranking; the published ACERAC rows are the noise-value critic's.
SHORT = {"defaults/acerac": "ACERAC", "noise-value/acerac": "ACERAC-nv", "defaults/acer": "ACER",
         "rllib/sac": "SAC", "rllib/ppo": "PPO", "defaults/td3": "TD3"}
PAPER_BUDGET = 3000000  # the paper's figure ends at 3M steps
# The paper's own order at 3M, read off its Figure 3 (its values were not published; the paper's
# value-critic ACERAC, docs/acerac.md#published-results).
PAPER_FIGURE = {"Ant": "ACERAC > ACER ≈ SAC > PPO", "HalfCheetah": "ACERAC ≳ ACER > SAC > PPO",
                "Hopper": "ACERAC ≈ ACER > PPO > SAC", "Walker2D": "PPO > ACERAC ≈ SAC > ACER"}


def ours_mean(set_name, env, algo, reduced, budget, pub):
    values = list(comparison.seed_values(seed_runs(set_name, env, algo, reduced), budget,
                                         pub).values())
    return (comparison.mean_sd(values)[0], len(values)) if values else (None, 0)


def ranked(scores):
    """'A > B > C' from {name: value}, best first (ties keep the row order)."""
    return " > ".join(name for name, _ in sorted(scores.items(), key=lambda kv: -kv[1]))


def ranking_table(budget):
    """Per env: our order at `budget` next to the published orders at `budget` and at 3M (the
    release data: the noise-value ACERAC, ACER, RLlib's SAC and PPO; TD3 has no published point
    at these budgets) and the paper's own order at 3M."""
    lines = [f"**Ranking** (best first; ours at {budget / 1e6:g}M over the seeds that finished, "
             "the number of seeds in brackets; ACERAC is the paper's value critic, ACERAC-nv the "
             "later noise-value critic, the one of the published release data)", "",
             f"| env | ours at {budget / 1e6:g}M | published at {budget / 1e6:g}M | "
             f"published at {PAPER_BUDGET / 1e6:g}M | the paper at {PAPER_BUDGET / 1e6:g}M "
             "(its Figure 3) |", "|---|---|---|---|---|"]
    for env in ENVS:
        ours, published = {}, {budget: {}, PAPER_BUDGET: {}}
        for _, set_name, algo, reduced, file, pub_algo, note in ROWS:
            name = SHORT[f"{set_name}/{algo}"]
            pub = comparison.published_row(file, pub_algo, env, budget)
            m, n = ours_mean(set_name, env, algo, reduced, budget, pub)
            if m is not None:
                ours[f"{name} ({n})"] = m
            if note:  # the published row is another variant's: it is ranked under that name
                continue
            for b in published:
                row = comparison.published_row(file, pub_algo, env, b)
                if row:
                    published[b][name] = float(row["return_mean"])
        cells = [ranked(ours) or "no run yet", ranked(published[budget]) or "—",
                 ranked(published[PAPER_BUDGET]) or "—", PAPER_FIGURE[env]]
        lines.append(f"| {env} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--budget", type=float, default=250000)
    p.add_argument("--write", metavar="FILE", help="update FILE's evidence-tables block")
    args = p.parse_args()
    tables = comparison.build_or_exit(
        lambda: "\n\n".join([table(env, args.budget) for env in ENVS] +
                              [ranking_table(args.budget), ppo_3m_table()]), "evidence_tables.py")
    marked_block.print_or_write(tables, args.write, "evidence tables", "evidence_tables.py")


if __name__ == "__main__":
    main()
