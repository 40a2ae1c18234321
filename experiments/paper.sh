#!/usr/bin/env bash
# The paper's whole grid: ACERAC, SAC, PPO and ACER on Hopper, Walker2D, HalfCheetah and Ant, 5 seeds,
# 3M steps each, evaluated every 30,000 steps over 5 deterministic episodes (the defaults), then
# the learning curves. Interrupt it any time and run it again: finished runs are skipped and
# unfinished ones resume from their last checkpoint.
#   experiments/paper.sh                 # local pool, one run per core
#   experiments/paper.sh --slurm         # one Slurm array task per run (80 tasks)
#   experiments/paper.sh --time-scales 1,3   # also the finer time discretisation
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${ACERAC_SWEEP_DIR:-$root/sweeps/paper}
"$root/scripts/sweep" --algos acerac,sac,ppo,acer --envs Hopper,Walker2D,HalfCheetah,Ant \
    --seeds 0-4 --out "$out" "$@"
"$root/scripts/plot" "$out"
