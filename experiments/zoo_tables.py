#!/usr/bin/python3
"""rl-baselines3-zoo's settings against the SB3 table, from the committed zoo runs
(experiments/zoo.sh, experiments/results/zoo/): PPO with gSDE (`--config-set zoo`) and with
Gaussian exploration (`ppo_white`) on the four Bullet envs at 2M steps next to the SB3 zoo's gSDE
and Gaussian rows (experiments/published/sb3_zoo.csv: the evaluation at the budget), with mean ±
sd over the seeds that finished, each seed, the ratio and the ± 2 sd mark
(experiments/comparison.py); then SAC on Hopper at 150k steps, gSDE beside Gaussian (the SB3 table
has SAC at 1M only, with Gaussian noise: it is shown for reference, not compared).

  experiments/zoo_tables.py                      # print the tables
  experiments/zoo_tables.py --write experiments/results/README.md
      # replace the block between "<!-- zoo tables -->" and "<!-- end zoo tables -->"
  experiments/zoo_tables.py --results DIR        # runs laid out as experiments/results/zoo
"""
import argparse
import os
import sys

import comparison  # the cells every results table shares (experiments/comparison.py)

ROOT = comparison.ROOT
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import marked_block  # noqa: E402  (experiments/results/README.md's generated block)

ENVS = ["Ant", "HalfCheetah", "Hopper", "Walker2D"]
PPO_BUDGET, SAC_BUDGET = 2000000, 150000
# (row label, zoo.sh's folder, the sb3_zoo.csv variant it is compared with)
PPO_ROWS = [("gSDE (`zoo`)", "ppo", "gSDE"),
            ("Gaussian (`zoo`, `--noise white`)", "ppo_white", "Gaussian")]
SAC_ROWS = [("gSDE (`zoo`)", "sac"), ("Gaussian (`zoo-gaussian`)", "sac_white")]
# Why a cell lies outside the published mean ± 2 sd, once both seeds say so; keyed by
# (env, row label). An explanation of a cell that is no longer outside stops the script.
EXPLAINED = {
    ("Ant", "gSDE (`zoo`)"):
        "both seeds fall for the first 0.6-0.7M steps (evaluations of 20 steps from 100k on), "
        "then stand and walk slowly: gSDE's std over the 256 ReLU features starts at 0.86-0.94 "
        "(2.5 x the Gaussian run's 0.37 from the same log sigma -1) and reaches 1.6-2.1 by 181k "
        "while the mean actions saturate (mean |A| 0.67-0.98 against 0.11 with Gaussian "
        "exploration, whose run is above SB3's Gaussian row); not explained: SB3's gSDE of the "
        "table's time (v0.10) reads as ours, and the table's older setting (time feature, no "
        "time-limit bootstrap; experiments/results/ablations/zoo_ant_2020) falls the same way "
        "to 0.6M and scores 549",
}


def ppo_table(results):
    lines = [f"**PPO with the zoo's settings at {PPO_BUDGET / 1e6:g}M steps**, against the SB3 "
             "zoo's rows", "",
             "| env | exploration | ours (mean ± sd, seeds) | each seed | published | ratio | |",
             "|---|---|---|---|---|---|---|"]
    for env in ENVS:
        for label, folder, variant in PPO_ROWS:
            pub = comparison.published_row("sb3_zoo", "ppo", env, PPO_BUDGET, variant)
            if pub is None:
                raise comparison.TableError(f"sb3_zoo.csv has no {variant} PPO row for {env} at "
                                            f"{PPO_BUDGET}")
            runs = comparison.seed_runs(os.path.join(results, folder, env, "ppo"))
            per_seed = comparison.seed_values(runs, PPO_BUDGET, pub)
            cells = comparison.cells(per_seed, pub, f"{env} / {label}",
                                     EXPLAINED.get((env, label)))
            lines.append(f"| {env} | {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def sac_table(results):
    pub = comparison.published_row("sb3_zoo", "sac", "Hopper", 1000000, "Gaussian")
    reference = (f"; the SB3 zoo's SAC (Gaussian) has {float(pub['return_mean']):.0f} ± "
                 f"{float(pub['return_spread']):.0f} at 1M") if pub else ""
    lines = [f"**SAC with the zoo's settings on Hopper at {SAC_BUDGET / 1e3:g}k steps** (the "
             f"evaluation at {SAC_BUDGET / 1e3:g}k), gSDE beside Gaussian (no published point at "
             f"this budget{reference})", "",
             "| exploration | ours (mean ± sd, seeds) | each seed |", "|---|---|---|"]
    for label, folder in SAC_ROWS:
        runs = comparison.seed_runs(os.path.join(results, folder, "Hopper", "sac"))
        per_seed = comparison.seed_values(runs, SAC_BUDGET, None)
        ours, seeds = comparison.cells(per_seed, None, f"Hopper / {label}")[:2]
        lines.append(f"| {label} | {ours} | {seeds} |")
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--results", default=os.path.join(ROOT, "experiments", "results", "zoo"),
                   help="the zoo runs' folder (default: the committed ones)")
    p.add_argument("--write", metavar="FILE", help="update FILE's zoo-tables block")
    args = p.parse_args()
    tables = comparison.build_or_exit(
        lambda: ppo_table(args.results) + "\n\n" + sac_table(args.results), "zoo_tables.py")
    marked_block.print_or_write(tables, args.write, "zoo tables", "zoo_tables.py")


if __name__ == "__main__":
    main()
