#!/usr/bin/env bash
# The paper's comparison at a reduced budget, and PPO at the full one (experiments/results/README.md):
#   1. every learning algorithm on Ant, HalfCheetah, Hopper and Walker2D, 250k steps, evaluated
#      every 10k steps over 5 deterministic episodes, seeds 0-2: ACERAC with the paper's critic
#      (defaults) and the authors' later noise-value critic (--config-set noise-value), ACER and TD3
#      with their defaults, SAC and PPO with the settings behind the published RLlib curves
#      (--config-set rllib);
#   2. PPO (--config-set rllib) on the four envs, 3M steps, seeds 0-4.
# Seed by seed, so that an unfinished sweep already compares every algorithm on the first seeds
# (and, within a seed, the short runs first).
# Interrupt it any time and run it again: finished runs are skipped, unfinished ones resume; runs
# committed under experiments/results/evidence count as finished, on any machine.
# Finished runs' config.ini and results.csv are then copied to experiments/results/evidence/
# (ACERAC's seed-0 runs stay where they are, in experiments/results/reduced_scale/), and
# experiments/results/README.md's evidence tables and docs/images/evidence/'s figures are drawn
# anew from them (experiments/evidence_figures.sh).
#   experiments/evidence.sh                  # local pool, one run per core, at low priority
#   experiments/evidence.sh --bin PATH       # another acerac binary (e.g. an installed one)
#   experiments/evidence.sh --jobs N         # N runs at a time (default 2), one core each
#   experiments/evidence.sh --collect        # only copy the finished runs
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${ACERAC_SWEEP_DIR:-$root/sweeps/evidence}
results=$root/experiments/results/evidence
envs=Ant,HalfCheetah,Walker2D,Hopper  # longest first, so a pool of two ends with both cores busy
# shellcheck source=experiments/sweep_common.sh
source "$root/experiments/sweep_common.sh"
parse_experiment_args evidence.sh "$@"
collect() {
    collect_runs "$out" "$results"
    python3 "$root/experiments/evidence_tables.py" --write "$root/experiments/results/README.md"
    "$root/experiments/evidence_figures.sh" > /dev/null
}

if [ $collect_only -eq 1 ]; then
    collect
    exit 0
fi

# ACERAC's seed-0 runs at 250k are committed already (experiments/results/reduced_scale, the same
# arguments): they count as finished runs of this sweep.
layout_reduced_scale_runs "$root/experiments/results" "$out"
adopt_committed_runs "$results" "$out"

run=(--steps 250000 --eval-every 10000 --checkpoint-every 10000)
ppo_3m=(--steps 3000000 --eval-every 10000 --checkpoint-every 100000 --config-set rllib)
# Within a seed the short runs first (PPO ~3 min, TD3 ~30 min, PPO at 3M ~30 min, SAC ~45 min,
# ACER ~70 min, ACERAC 1-2 h on a free core): a session that ends, or a machine that is replaced,
# loses only unfinished runs, so the most runs finish first.
for seed in 0 1 2; do
    "${sweep[@]}" --algos ppo --envs "$envs" --seeds "$seed" --out "$out/rllib" \
        -- "${run[@]}" --config-set rllib
    "${sweep[@]}" --algos td3 --envs "$envs" --seeds "$seed" --out "$out/defaults" -- "${run[@]}"
    "${sweep[@]}" --algos ppo --envs "$envs" --seeds "$seed" --out "$out/ppo_3m" -- "${ppo_3m[@]}"
    "${sweep[@]}" --algos sac --envs "$envs" --seeds "$seed" --out "$out/rllib" \
        -- "${run[@]}" --config-set rllib
    "${sweep[@]}" --algos acer,acerac --envs "$envs" --seeds "$seed" --out "$out/defaults" \
        -- "${run[@]}"
    "${sweep[@]}" --algos acerac --envs "$envs" --seeds "$seed" --out "$out/noise-value" \
        -- "${run[@]}" --config-set noise-value
    collect
done
"${sweep[@]}" --algos ppo --envs "$envs" --seeds 3-4 --out "$out/ppo_3m" -- "${ppo_3m[@]}"
collect
