#!/usr/bin/env bash
# experiments/sweep_common.sh: committed runs count as finished on a fresh machine (adopted with a
# "committed run" DONE file, never overwriting a sweep's own finished run), collect_runs copies
# only the sweep's own finished runs, ACERAC's reduced-scale runs are laid out under the evidence
# sweep's folder names, --bin reaches bin_args, --jobs the sweep, and bad arguments are one line
# with exit 2.
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
# shellcheck source=experiments/sweep_common.sh
source "$root/experiments/sweep_common.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; failures=$((failures + 1)); fi; }

results=$tmp/results out=$tmp/out
mkdir -p "$results/rllib/Ant/ppo/seed0" "$out/rllib/Ant/sac/seed0" "$out/rllib/Hopper/ppo/seed1"
printf 'algo = ppo\n' > "$results/rllib/Ant/ppo/seed0/config.ini"
printf 'step,return\n0,1\n' > "$results/rllib/Ant/ppo/seed0/results.csv"
# The sweep's own finished run, also committed: adoption must leave its DONE alone.
mkdir -p "$results/rllib/Ant/sac/seed0"
printf 'algo = sac\n' > "$results/rllib/Ant/sac/seed0/config.ini"
printf 'old\n' > "$results/rllib/Ant/sac/seed0/results.csv"
printf 'algo = sac\n' > "$out/rllib/Ant/sac/seed0/config.ini"
printf 'new\n' > "$out/rllib/Ant/sac/seed0/results.csv"
echo "finished" > "$out/rllib/Ant/sac/seed0/DONE"
# An unfinished run (no DONE) is not collected.
printf 'partial\n' > "$out/rllib/Hopper/ppo/seed1/results.csv"

adopt_committed_runs "$results" "$out"
check "committed run adopted as finished" \
    'grep -q "committed run" "$out/rllib/Ant/ppo/seed0/DONE" && cmp -s "$results/rllib/Ant/ppo/seed0/results.csv" "$out/rllib/Ant/ppo/seed0/results.csv"'
check "a finished run of the sweep is not overwritten" \
    'grep -q "^finished" "$out/rllib/Ant/sac/seed0/DONE" && grep -q new "$out/rllib/Ant/sac/seed0/results.csv"'
adopt_committed_runs "$results" "$out"  # idempotent
check "adoption twice changes nothing" '[ "$(cat "$out/rllib/Ant/ppo/seed0/DONE")" = "committed run" ]'

collect_runs "$out" "$results"
check "the sweep's finished run is collected" 'grep -q new "$results/rllib/Ant/sac/seed0/results.csv"'
check "an unfinished run is not collected" '[ ! -e "$results/rllib/Hopper/ppo/seed1" ]'
check "adopted runs are not copied back" '[ "$(find "$results" -name DONE | wc -l)" -eq 0 ]'

# ACERAC's reduced-scale runs: value critic -> defaults/, noise-value -> noise-value/, every seed.
reduced=$tmp/reduced_results layout=$tmp/layout
for run in value/Ant/acerac/seed0 noise-value/Hopper/acerac/seed2; do
    mkdir -p "$reduced/reduced_scale/$run"
    printf 'algo = acerac\n' > "$reduced/reduced_scale/$run/config.ini"
    echo "$run" > "$reduced/reduced_scale/$run/results.csv"
done
mkdir -p "$layout/defaults/Ant/acerac/seed0"
echo "finished" > "$layout/defaults/Ant/acerac/seed0/DONE"
layout_reduced_scale_runs "$reduced" "$layout"
check "noise-value run laid out under noise-value/, marked committed"     'grep -q "noise-value/Hopper/acerac/seed2" "$layout/noise-value/Hopper/acerac/seed2/results.csv" && grep -q "committed run" "$layout/noise-value/Hopper/acerac/seed2/DONE"'
check "a finished run of the sweep is kept"     'grep -q "^finished" "$layout/defaults/Ant/acerac/seed0/DONE" && [ ! -e "$layout/defaults/Ant/acerac/seed0/results.csv" ]'
check "only the two critics' folders" '[ "$(ls "$layout" | tr "\n" " ")" = "defaults noise-value " ]'

(parse_experiment_args noise.sh --bin /x/acerac && [ "${bin_args[*]}" = "--bin /x/acerac" ] \
    && [ "${sweep[*]: -2}" = "--bin /x/acerac" ]) > /dev/null
bin_rc=$?
check "--bin reaches bin_args and the sweep" '[ $bin_rc -eq 0 ]'

(parse_experiment_args zoo.sh --jobs 3 && [ "${sweep[*]: -2}" = "-j 3" ]) > /dev/null
jobs_rc=$?
check "--jobs reaches the sweep" '[ $jobs_rc -eq 0 ]'
err=$( (parse_experiment_args zoo.sh --jobs 0) 2>&1; echo "exit=$?")
check "--jobs 0 refused, naming the value" \
    'grep -q "positive integer, got '"'"'0'"'"'" <<< "$err" && grep -q "exit=2" <<< "$err"'
err=$( (parse_experiment_args zoo.sh -j) 2>&1; echo "exit=$?")
check "-j without a number refused" 'grep -q "got '"'"''"'"'" <<< "$err" && grep -q "exit=2" <<< "$err"'

err=$( (parse_experiment_args evidence.sh --bogus) 2>&1; echo "exit=$?")
check "unknown argument refused in one line" \
    'grep -q "evidence.sh: unknown argument '"'"'--bogus'"'"'" <<< "$err" && grep -q "exit=2" <<< "$err"'
err=$( (parse_experiment_args zoo.sh --bin) 2>&1; echo "exit=$?")
check "--bin without a path refused" 'grep -q "needs a path" <<< "$err" && grep -q "exit=2" <<< "$err"'

echo "$failures failure(s)"
[ $failures -eq 0 ]
