#!/usr/bin/env bash
# One-seed ablations behind the explanations of the evidence and zoo tables (experiments/results/
# README.md), each a published run's setting that the config sets leave out, evaluated every 10k
# steps over 5 deterministic episodes:
#   ppo_walker_no_truncation_bootstrap/  PPO --config-set rllib on Walker2D, 1M steps, a time-limit
#                                        end counted as terminal as RLlib 0.8 did;
#   ppo_walker_free_log_std/             the same set with one state-independent log-std;
#   zoo_ant_2020/                        PPO --config-set zoo (gSDE) on Ant, 2M steps, as the SB3
#                                        table's runs had it: time feature, no time-limit bootstrap;
#   sac_walker_no_termination_bootstrap/ SAC --config-set rllib on Walker2D, 100k steps, no
#                                        bootstrap at falls (the set has RLlib's no_done_at_end);
#   ppo_walker_clip_actions/             PPO --config-set rllib on Walker2D, 1M steps, the env
#                                        charged for the clipped action (RLlib's clip_actions);
#   zoo_ant_clip_actions/                PPO --config-set zoo (gSDE) on Ant, 2M steps, the same
#                                        (SB3 clips before env.step).
# Seed 0 each. Interrupt it any time and run it again: finished runs are skipped, unfinished ones
# resume; committed runs count as finished. Finished runs' config.ini and results.csv are copied
# to experiments/results/ablations/.
#   experiments/ablations.sh [--bin PATH] [--jobs N] [--collect]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${ACERAC_SWEEP_DIR:-$root/sweeps/ablations}
results=$root/experiments/results/ablations
# shellcheck source=experiments/sweep_common.sh
source "$root/experiments/sweep_common.sh"
parse_experiment_args ablations.sh "$@"

run=(--eval-every 10000 --checkpoint-every 100000)
if [ $collect_only -eq 0 ]; then
    adopt_committed_runs "$results" "$out"
    "${sweep[@]}" --algos ppo --envs Walker2D --seeds 0 \
        --out "$out/ppo_walker_no_truncation_bootstrap" \
        -- --config-set rllib --bootstrap-at-truncation false --steps 1000000 "${run[@]}"
    "${sweep[@]}" --algos ppo --envs Walker2D --seeds 0 --out "$out/ppo_walker_free_log_std" \
        -- --config-set rllib --log-std free --steps 1000000 "${run[@]}"
    "${sweep[@]}" --algos ppo --envs Ant --seeds 0 --out "$out/zoo_ant_2020" \
        -- --config-set zoo --time-feature true --bootstrap-at-truncation false "${run[@]}"
    "${sweep[@]}" --algos sac --envs Walker2D --seeds 0 \
        --out "$out/sac_walker_no_termination_bootstrap" \
        -- --config-set rllib --bootstrap-at-termination false --steps 100000 "${run[@]}"
    "${sweep[@]}" --algos ppo --envs Walker2D --seeds 0 --out "$out/ppo_walker_clip_actions" \
        -- --config-set rllib --clip-actions true --steps 1000000 "${run[@]}"
    "${sweep[@]}" --algos ppo --envs Ant --seeds 0 --out "$out/zoo_ant_clip_actions" \
        -- --config-set zoo --clip-actions true "${run[@]}"
fi
collect_runs "$out" "$results"
