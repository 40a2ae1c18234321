#!/usr/bin/env bash
# The reduced-scale reproduction: ACERAC in both variants (the paper's V(s) critic, and the
# authors' later noise-value critic with its config set) on Hopper, Walker2D, HalfCheetah and
# Ant, 250k steps, evaluated every 10k steps over 5 deterministic episodes, then the curves next
# to the published ones (scripts/plot --published: ours / published at 0.25M). Interrupt it any
# time and run it again: finished runs are skipped and unfinished ones resume.
#   experiments/reduced_scale.sh                 # seed 0, local pool, one run per core
#   experiments/reduced_scale.sh --seeds 0-2     # more seeds
#   experiments/reduced_scale.sh --slurm         # one Slurm array task per run
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${ACERAC_SWEEP_DIR:-$root/sweeps/reduced_scale}
seeds=0
args=()
while [ $# -gt 0 ]; do
    case "$1" in
        --seeds) seeds=$2; shift 2 ;;
        *) args+=("$1"); shift ;;
    esac
done
run=(--steps 250000 --eval-every 10000 --checkpoint-every 10000)
# Longest runs first (Ant, then HalfCheetah), so a pool of two ends with both cores busy; the
# noise-value variant first, as it is the one behind the published 0.25M column.
envs=Ant,HalfCheetah,Walker2D,Hopper
"$root/scripts/sweep" --algos acerac --envs "$envs" --seeds "$seeds" \
    --out "$out/noise-value" "${args[@]}" -- "${run[@]}" --config-set noise-value
"$root/scripts/sweep" --algos acerac --envs "$envs" --seeds "$seeds" \
    --out "$out/value" "${args[@]}" -- "${run[@]}"
"$root/scripts/plot" "$out/value" --published
"$root/scripts/plot" "$out/noise-value" --published
