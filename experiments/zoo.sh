#!/usr/bin/env bash
# rl-baselines3-zoo's PPO on the four Bullet envs at its budget (issue: smooth exploration as SB3
# does it): `--config-set zoo` (gSDE, observation and reward normalisation, 16 envs, 2M steps;
# docs/baselines.md#ppo-with-the-zoos-settings), seeds 0 and 1, evaluated every 10k steps over 5
# deterministic episodes, against the SB3 table's PPO rows (experiments/published/README.md).
# Interrupt it any time and run it again: finished runs are skipped, unfinished ones resume.
# Finished runs' config.ini and results.csv are then copied to experiments/results/zoo/.
#   experiments/zoo.sh                  # local pool, one run per core, at low priority
#   experiments/zoo.sh --bin PATH       # another acerac binary (e.g. an installed one)
#   experiments/zoo.sh --collect        # only copy the finished runs
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${ACERAC_SWEEP_DIR:-$root/sweeps/zoo}
results=$root/experiments/results/zoo
sweep=(nice -n 19 "$root/scripts/sweep" -j 2 --threads-per-run 1)
collect_only=0
while [ $# -gt 0 ]; do
    case "$1" in
        --bin) sweep+=(--bin "$2"); shift 2 ;;
        --collect) collect_only=1; shift ;;
        *) echo "zoo.sh: unknown argument '$1'" >&2; exit 2 ;;
    esac
done

collect() {
    local done_file run rel
    while IFS= read -r done_file; do
        run=$(dirname "$done_file")
        rel=${run#"$out"/}
        mkdir -p "$results/$rel"
        cp "$run/config.ini" "$run/results.csv" "$results/$rel/"
    done < <(find "$out" -name DONE 2> /dev/null | sort)
}

if [ $collect_only -eq 0 ]; then
    for seed in 0 1; do
        "${sweep[@]}" --algos ppo --envs Ant,HalfCheetah,Walker2D,Hopper --seeds "$seed" \
            --out "$out/ppo" -- --config-set zoo --eval-every 10000 --checkpoint-every 100000
        collect
    done
fi
collect
