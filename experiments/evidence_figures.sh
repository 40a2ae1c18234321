#!/usr/bin/env bash
# The evidence figures of the README, from the committed runs only: one figure per env (mean ± sd
# over the seeds that finished, published points with their spread) and all four side by side,
# drawn by scripts/plot --per-env --published into docs/images/evidence/ (PPO at 3M steps into its
# ppo_3m/ folder). ACERAC's seed-0 runs live in experiments/results/reduced_scale/; they are laid
# out beside the evidence runs as evidence.sh's sweep holds them (layout_reduced_scale_runs).
#   experiments/evidence_figures.sh [OUT_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=experiments/sweep_common.sh
source "$root/experiments/sweep_common.sh"
out=${1:-$root/docs/images/evidence}
runs=$(mktemp -d) ppo_3m=$(mktemp -d)
trap 'rm -rf "$runs" "$ppo_3m"' EXIT
cp -r "$root/experiments/results/evidence/." "$runs/"
# PPO at 3M has figures of its own (a 3M axis would squash the 250k comparison).
[ -d "$runs/ppo_3m" ] && mv "$runs/ppo_3m" "$ppo_3m/runs"
layout_reduced_scale_runs "$root/experiments/results" "$runs"
mkdir -p "$out"
"$root/scripts/plot" "$runs" --per-env --published --out "$out" > /dev/null
rm -f "$out/smoothness.png"  # the README's evidence shows returns; smoothness is compare_noise's
if [ -d "$ppo_3m/runs" ]; then
    mkdir -p "$out/ppo_3m"
    "$root/scripts/plot" "$ppo_3m/runs" --per-env --published --out "$out/ppo_3m" > /dev/null
    rm -f "$out/ppo_3m/smoothness.png"
fi
find "$out" -name 'learning_curves*.png' | sort
