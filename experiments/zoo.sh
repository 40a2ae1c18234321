#!/usr/bin/env bash
# rl-baselines3-zoo's settings at their budget, against the SB3 table (experiments/published/
# sb3_zoo.csv), seeds 0 and 1, evaluated every 10k steps over 5 deterministic episodes:
#   ppo/       PPO `--config-set zoo` (gSDE, observation and reward normalisation, 16 envs, 2M
#              steps; docs/baselines.md#ppo-with-the-zoos-settings) on the four Bullet envs;
#   ppo_white/ the same with Gaussian exploration (the table's "Gaussian" row): --noise white and
#              the free log-std started where the zoo's log_std_init puts it (-2, Ant -1);
#   sac/       SAC `--config-set zoo` (gSDE) on Hopper at the Hopper check's 150k steps, beside
#              `zoo-gaussian` (sac_white/).
# Interrupt it any time and run it again: finished runs are skipped, unfinished ones resume; runs
# committed under experiments/results/zoo count as finished, on any machine.
# Finished runs' config.ini and results.csv are then copied to experiments/results/zoo/, and
# experiments/results/README.md's zoo tables are written anew from them (experiments/zoo_tables.py).
#   experiments/zoo.sh                  # local pool, one run per core, at low priority
#   experiments/zoo.sh --bin PATH       # another acerac binary (e.g. an installed one)
#   experiments/zoo.sh --jobs N         # N runs at a time (default 2), one core each
#   experiments/zoo.sh --collect        # only copy the finished runs
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${ACERAC_SWEEP_DIR:-$root/sweeps/zoo}
results=$root/experiments/results/zoo
# shellcheck source=experiments/sweep_common.sh
source "$root/experiments/sweep_common.sh"
parse_experiment_args zoo.sh "$@"
collect() {
    collect_runs "$out" "$results"
    python3 "$root/experiments/zoo_tables.py" --write "$root/experiments/results/README.md"
}

run=(--eval-every 10000 --checkpoint-every 100000)
if [ $collect_only -eq 0 ]; then
    adopt_committed_runs "$results" "$out"
    for seed in 0 1; do
        "${sweep[@]}" --algos ppo --envs Ant,HalfCheetah,Walker2D,Hopper --seeds "$seed" \
            --out "$out/ppo" -- --config-set zoo "${run[@]}"
        for env in Ant HalfCheetah Walker2D Hopper; do
            log_std=$([ "$env" = Ant ] && echo -1 || echo -2)
            "${sweep[@]}" --algos ppo --envs "$env" --seeds "$seed" --out "$out/ppo_white" \
                -- --config-set zoo --noise white --init-log-std "$log_std" "${run[@]}"
        done
        "${sweep[@]}" --algos sac --envs Hopper --seeds "$seed" --out "$out/sac" \
            -- --config-set zoo --steps 150000 "${run[@]}"
        "${sweep[@]}" --algos sac --envs Hopper --seeds "$seed" --out "$out/sac_white" \
            -- --config-set zoo-gaussian --steps 150000 "${run[@]}"
        collect
    done
fi
collect
