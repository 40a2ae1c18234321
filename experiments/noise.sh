#!/usr/bin/env bash
# The recorded comparison of exploration noises (docs/noise.md#comparing-the-noises): every
# variant of scripts/compare_noise (SAC white / pink / AR(1) / gSDE, PPO white / gSDE, TD3 white /
# pink, ACERAC) on Hopper and HalfCheetah at --time-scale 1 and 3, 30k steps, evaluated at 10k, 20k
# and 30k over 5 deterministic episodes, seed 0, learning starts 3000 for the off-policy agents
# (their per-env defaults, up to 10k and x3 at K = 3, would leave some runs without an update).
# Interrupt it any time and run it again: finished runs are skipped, unfinished ones resume; runs
# committed under experiments/results/noise count as finished, on any machine.
# Finished runs' config.ini and results.csv are then copied to experiments/results/noise/, and
# docs/noise.md's table is written anew from them.
#   experiments/noise.sh                  # local pool, one run per core, at low priority
#   experiments/noise.sh --bin PATH       # another acerac binary (e.g. an installed one)
#   experiments/noise.sh --jobs N         # N runs at a time (default 2), one core each
#   experiments/noise.sh --collect        # only copy the finished runs and write the table
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${ACERAC_SWEEP_DIR:-$root/sweeps/noise}
results=$root/experiments/results/noise
# shellcheck source=experiments/sweep_common.sh
source "$root/experiments/sweep_common.sh"
parse_experiment_args noise.sh "$@"

protocol=(--steps 30000 --evals 3 --seeds 0 --learning-starts 3000)
if [ $collect_only -eq 0 ]; then
    adopt_committed_runs "$results" "$out"
    nice -n 19 "$root/scripts/compare_noise" "${protocol[@]}" -j 2 --out "$out" \
        "${bin_args[@]}" > /dev/null
fi
collect_runs "$out" "$results"
"$root/scripts/compare_noise" --table-only --out "$results" --write "$root/docs/noise.md" \
    > /dev/null
