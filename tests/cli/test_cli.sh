#!/usr/bin/env bash
# The acerac command line end to end: output schemas, error handling, config round trip.
# usage: test_cli.sh path/to/acerac
set -u
bin=${1:?usage: test_cli.sh path/to/acerac}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }

# expect_error "description" "needle" args...: exit code 2, one line on stderr naming needle.
expect_error() {
    local what=$1 needle=$2; shift 2
    "$bin" "$@" > "$tmp/out" 2> "$tmp/err"; local rc=$?
    if [ $rc -ne 2 ]; then fail "$what: exit $rc, want 2"; return; fi
    if ! grep -qF -- "$needle" "$tmp/err"; then fail "$what: stderr lacks '$needle': $(cat "$tmp/err")"; return; fi
    if [ "$(grep -c . "$tmp/err")" -ne 1 ]; then fail "$what: want one error line, got: $(cat "$tmp/err")"; return; fi
    if grep -qi "terminate called\|stack\|core dumped" "$tmp/err"; then fail "$what: crash output"; return; fi
    pass "$what"
}

# --- envs
"$bin" envs > "$tmp/envs" || fail "envs exits non-zero"
grep -Eq '^Pendulum +3 +1 +200' "$tmp/envs" && pass "envs lists Pendulum 3/1/200" || fail "envs: $(cat "$tmp/envs")"

# --- rollout
"$bin" rollout --env Pendulum --policy random --episodes 3 --seed 5 --out "$tmp/r.csv" 2> "$tmp/sum" \
    || fail "rollout exits non-zero"
[ "$(head -1 "$tmp/r.csv")" = "episode,seed,return,length,action_msd,action_hf_power,action_mean_freq_hz" ] && pass "rollout header" || fail "rollout header: $(head -1 "$tmp/r.csv")"
# Uniform actions in [-1, 1] are white noise: msd 2 var = 2/3, mean frequency ~ Nyquist/2 = 5 Hz.
awk -F, 'NR>1 && ($5 < 0.4 || $5 > 0.95 || $7 < 4.5 || $7 > 5.6) {exit 1}' "$tmp/r.csv" \
    && pass "rollout smoothness of random actions (msd ~ 2/3, mean frequency ~ 5 Hz)" || fail "rollout smoothness: $(cat "$tmp/r.csv")"
[ "$(grep -c . "$tmp/r.csv")" -eq 4 ] && pass "rollout rows" || fail "rollout: want 3 rows"
awk -F, 'NR>1 && ($2 != 4+NR-1 || $4 != 200) {exit 1}' "$tmp/r.csv" && pass "rollout seeds S+k, length 200" || fail "rollout seeds/lengths: $(cat "$tmp/r.csv")"
grep -q "3 episodes, return" "$tmp/sum" && pass "rollout summary line" || fail "rollout summary: $(cat "$tmp/sum")"
"$bin" rollout --env Pendulum --policy zero --episodes 2 --seed 5 > "$tmp/z1.csv" 2>/dev/null
"$bin" rollout --env Pendulum --policy const:-0.0 --episodes 2 --seed 5 > "$tmp/z2.csv" 2>/dev/null
cmp -s "$tmp/z1.csv" "$tmp/z2.csv" && pass "rollout zero == const:-0.0 (negative values parse)" || fail "zero vs const:-0.0 differ"
awk -F, 'NR>1 && ($5 != 0 || $6 != 0 || $7 != 0) {exit 1}' "$tmp/z1.csv" \
    && pass "rollout: constant actions are perfectly smooth" || fail "rollout zero smoothness: $(cat "$tmp/z1.csv")"
"$bin" rollout --env Pendulum --policy const:1 --episodes 1 --seed 5 > "$tmp/c1.csv" 2>/dev/null
cmp -s "$tmp/z1.csv" "$tmp/c1.csv" && fail "const:1 gives the zero policy's returns" || pass "const:1 differs from zero"

# --- train: run folder and results schema
"$bin" train --algo random --env Pendulum --steps 600 --eval-every 200 --eval-episodes 2 --log-every 100 \
    --seed 3 --run-dir "$tmp/run" > /dev/null 2>&1 || fail "train random exits non-zero"
[ "$(head -1 "$tmp/run/results.csv")" = "time_step,eval_return_mean,eval_return_std,eval_length_mean,wall_time_s,eval_action_msd,eval_action_hf_power,train_action_msd,train_action_hf_power,eval_action_mean_freq_hz,train_action_mean_freq_hz" ] \
    && pass "results.csv header" || fail "results.csv header: $(head -1 "$tmp/run/results.csv")"
[ "$(cut -d, -f1 "$tmp/run/results.csv" | tail -n +2 | tr '\n' ' ')" = "0 200 400 600 " ] \
    && pass "results.csv evaluations at 0, 200, 400, 600" || fail "results.csv rows: $(cat "$tmp/run/results.csv")"
awk -F, 'NR>1 && ($4 != 200 || $2 > -1 || $2 < -2000) {exit 1}' "$tmp/run/results.csv" \
    && pass "results.csv values plausible (Pendulum returns, length 200)" || fail "results values: $(cat "$tmp/run/results.csv")"
for f in config.ini train.log progress.csv DONE; do
    [ -s "$tmp/run/$f" ] && pass "run folder has $f" || fail "run folder lacks $f"
done
head -1 "$tmp/run/progress.csv" | grep -q "^time_step,steps_per_s,train_return_mean" \
    && pass "progress.csv header" || fail "progress.csv header: $(head -1 "$tmp/run/progress.csv")"
[ "$(grep -c . "$tmp/run/progress.csv")" -eq 7 ] && pass "progress.csv rows every 100 steps" || fail "progress rows"

# --- config round trip: the resolved config reproduces the run
"$bin" train --config "$tmp/run/config.ini" --run-dir "$tmp/run2" > /dev/null 2>&1 || fail "train --config exits non-zero"
if cut -d, -f1-4 "$tmp/run/results.csv" | cmp -s - <(cut -d, -f1-4 "$tmp/run2/results.csv"); then
    pass "config.ini round trip reproduces results.csv"
else fail "config round trip differs"; fi
"$bin" train --config "$tmp/run/config.ini" --run-dir "$tmp/run3" --seed 4 > /dev/null 2>&1
cut -d, -f1-4 "$tmp/run/results.csv" | cmp -s - <(cut -d, -f1-4 "$tmp/run3/results.csv") \
    && fail "flag --seed did not override the config file" || pass "flags override the config file"

# --- errors: exit 2, one line naming the bad value, no run folder left behind
expect_error "unknown env" "NoSuchEnv" rollout --env NoSuchEnv --episodes 1
expect_error "unknown env lists choices" "Pendulum" train --algo random --env NoSuchEnv --run-dir "$tmp/e1"
expect_error "unknown algo" "no-such-algo" train --algo no-such-algo --env Pendulum --run-dir "$tmp/e2"
expect_error "unknown algo lists choices" "random" train --algo no-such-algo --env Pendulum
expect_error "negative steps" "-5" train --algo random --env Pendulum --steps -5 --run-dir "$tmp/e3"
expect_error "zero eval-episodes" "eval-episodes" train --algo random --env Pendulum --eval-episodes 0 --run-dir "$tmp/e4"
expect_error "non-numeric steps" "abc" train --algo random --env Pendulum --steps abc --run-dir "$tmp/e5"
expect_error "bad const policy" "abc" rollout --env Pendulum --policy const:abc
expect_error "unknown policy" "wiggle" rollout --env Pendulum --policy wiggle
expect_error "zero episodes" "episodes" rollout --env Pendulum --episodes 0
expect_error "missing config file" "nope.ini" train --algo random --env Pendulum --config "$tmp/nope.ini" --run-dir "$tmp/e6"
expect_error "missing actions file" "missing.csv" replay --env Pendulum --qpos=0 --actions "$tmp/missing.csv"
expect_error "time scale on Pendulum" "time-scale" train --algo random --env Pendulum --time-scale 2 --run-dir "$tmp/e7"
expect_error "run dir not empty" "not empty" train --algo random --env Pendulum --run-dir "$tmp/run"
# Malformed config files: each a one-line error naming the key and the file.
bad_config() {  # description needle config-text [algo]
    local what=$1 needle=$2 text=$3 algo=${4:-random}
    printf '%s\n' "$text" > "$tmp/bad.ini"
    expect_error "config: $what" "$needle" train --algo $algo --env Pendulum --config "$tmp/bad.ini" --run-dir "$tmp/e8"
    grep -qF "bad.ini" "$tmp/err" || fail "config: $what: error does not name the file"
}
bad_config "unknown key" "unknown key 'nosuch'" "nosuch = 1"
bad_config "wrong type" "key 'steps': bad value 'abc'" "steps = abc"
bad_config "out of range" "eval-episodes" "eval-episodes = 0"
bad_config "negative steps" "steps" "steps = -3"
bad_config "unknown section" "unknown section [other]" $'[other]\nsteps = 5'
bad_config "bad bool" "rescale-for-time-scale" "rescale-for-time-scale = maybe"
bad_config "bool with junk" "'12abc' is not true or false" "rescale-for-time-scale = 12abc"
bad_config "list for a number" "one value expected" "steps = [5, 6]"
# Leading zeros are decimal, in a file and as a flag alike (CLI11 alone read "010" as octal 8).
printf 'algo = random\nenv = Pendulum\neval-every = 0100\n' > "$tmp/zeros.ini"
[ "$("$bin" train --config "$tmp/zeros.ini" --print-config 2>/dev/null | grep '^eval-every')" = "eval-every = 100" ] \
    && [ "$("$bin" train --algo random --env Pendulum --eval-every 0100 --print-config 2>/dev/null | grep '^eval-every')" = "eval-every = 100" ] \
    && pass "010-style integers are decimal in files and flags" || fail "leading zeros: not read as decimal"
bad_config "bad cutoff" "smoothness-cutoff-hz" "smoothness-cutoff-hz = 0"
if "$bin" train --algo acerac --env Pendulum --help > /dev/null 2>&1; then
    bad_config "acerac noise-alpha out of range" "--noise-alpha" "noise-alpha = 1.5" acerac
    bad_config "acerac window-length not an integer" "key 'window-length'" "window-length = 2.5" acerac
    bad_config "line without =" "bad.ini:2: expected key = value" $'steps = 5\nsteps5' acerac
    bad_config "key given twice" "bad.ini:2: key given twice" $'steps = 5\nsteps = 6' acerac
fi
# Deprecated names (docs/glossary.md): old config keys and flags still work, with one warning.
if "$bin" train --algo acerac --env Pendulum --help > /dev/null 2>&1; then
    printf 'sigma = 0.3\n' > "$tmp/old.ini"
    "$bin" train --algo acerac --env Pendulum --config "$tmp/old.ini" --memory 700 --steps 0 \
        --eval-episodes 1 --run-dir "$tmp/old" > /dev/null 2> "$tmp/old.err"
    grep -q "^noise-std = 0.3$" "$tmp/old/config.ini" && grep -q "^buffer-size = 700$" "$tmp/old/config.ini" \
        && grep -q "key 'sigma' is deprecated, use 'noise-std'" "$tmp/old.err" \
        && grep -q -- "--memory is deprecated, use --buffer-size" "$tmp/old.err" \
        && pass "old key sigma and old flag --memory accepted with a deprecation warning" \
        || fail "deprecated names: $(cat "$tmp/old.err")"
fi
printf 'algo = "nope"\nenv = "Pendulum"\n' > "$tmp/bad.ini"
expect_error "config: unknown algo" "nope" train --config "$tmp/bad.ini" --run-dir "$tmp/e9"
printf 'algo = "random"\nenv = "Nope"\n' > "$tmp/bad.ini"
expect_error "config: unknown env" "Nope" train --config "$tmp/bad.ini" --run-dir "$tmp/e9"

# --- time scale: every option of every algorithm is rescaled by its declared time meaning
# (recorded next to it in config.ini), and options given as flags are kept as given.
if "$bin" envs | grep -q '^Hopper'; then
    for algo in $("$bin" algos --names); do
        for k in 1 3; do
            "$bin" train --algo $algo --env Hopper --time-scale $k --steps 0 --eval-episodes 1 \
                --gamma 0.95 --run-dir "$tmp/ts$k-$algo" > /dev/null 2>&1 \
                || { [ $algo = random ] && "$bin" train --algo $algo --env Hopper --time-scale $k \
                     --steps 0 --eval-episodes 1 --run-dir "$tmp/ts$k-$algo" > /dev/null 2>&1; } \
                || fail "time-scale $k run of $algo failed"
        done
        msg=$(python3 "$(dirname "$0")/check_time_scale.py" "$tmp/ts1-$algo/config.ini" \
              "$tmp/ts3-$algo/config.ini" 3 gamma) \
            && pass "time-scale 3, $algo: $msg" || fail "time-scale 3, $algo: $msg"
    done
fi

# --- evaluate: the last checkpoint of a run
"$bin" train --algo random --env Pendulum --steps 400 --eval-every 200 --checkpoint-every 200 \
    --run-dir "$tmp/evalrun" > /dev/null 2>&1
"$bin" evaluate --run-dir "$tmp/evalrun" --episodes 3 > "$tmp/ev.csv" 2> "$tmp/ev.err" || fail "evaluate exits non-zero"
[ "$(head -1 "$tmp/ev.csv")" = "episode,seed,return,length" ] && [ "$(grep -c . "$tmp/ev.csv")" -eq 4 ] \
    && grep -q "checkpoint at step 400" "$tmp/ev.err" && pass "evaluate: 3 episodes of the step-400 checkpoint" \
    || fail "evaluate output: $(cat "$tmp/ev.csv" "$tmp/ev.err")"
expect_error "evaluate: not a run" "not a run folder" evaluate --run-dir "$tmp/nowhere"
# A normalised run: evaluate reads the statistics from the checkpoint, so with the seeds of the
# run's last evaluation (its third: seed + 1e9 + 2 x 2) it scores what results.csv recorded.
"$bin" train --algo ppo --env Pendulum --steps 1000 --eval-every 500 --eval-episodes 2 \
    --horizon 200 --normalize-obs true --normalize-reward true --seed 0 \
    --run-dir "$tmp/normrun" > /dev/null 2>&1 || fail "train --normalize-obs true exits non-zero"
"$bin" evaluate --run-dir "$tmp/normrun" --episodes 2 --seed 1000000004 > "$tmp/normev.csv" \
    2> /dev/null || fail "evaluate of a normalised run exits non-zero"
# matches_last_eval RESULTS_CSV EVALUATE_CSV: prints both means; succeeds when evaluate's mean
# return is the run's last evaluation, to 1e-9 relative.
matches_last_eval() {
    python3 - "$1" "$2" << 'PY'
import csv, sys
last = list(csv.DictReader(open(sys.argv[1])))[-1]
returns = [float(r["return"]) for r in csv.DictReader(open(sys.argv[2]))]
mean = sum(returns) / len(returns)
recorded = float(last["eval_return_mean"])
print(f"step {last['time_step']}: evaluate {mean:.6f}, results.csv {recorded:.6f}")
sys.exit(0 if abs(mean - recorded) <= 1e-9 * max(1.0, abs(recorded)) else 1)
PY
}
msg=$(matches_last_eval "$tmp/normrun/results.csv" "$tmp/normev.csv") && pass "evaluate of a --normalize-obs run uses its statistics: $msg" \
  || fail "evaluate of a normalised run differs from its last evaluation: $msg"
# rollout --policy RUN_DIR: the run's deterministic actions on its own env, so with the same seeds
# its episodes are evaluate's, return for return.
"$bin" rollout --policy "$tmp/normrun" --episodes 2 --seed 1000000004 --out "$tmp/normroll.csv" \
    2> /dev/null || fail "rollout --policy RUN_DIR exits non-zero"
if [ "$(cut -d, -f3 "$tmp/normroll.csv")" = "$(cut -d, -f3 "$tmp/normev.csv")" ] \
    && [ "$(grep -c . "$tmp/normroll.csv")" -eq 3 ]; then
    pass "rollout --policy RUN_DIR: the returns of evaluate, episode for episode"
else
    fail "rollout --policy RUN_DIR vs evaluate: $(cat "$tmp/normroll.csv" "$tmp/normev.csv")"
fi
# --clip-actions: kept in config.ini, and it changes the run only through the rewards of actions
# beyond the bounds: the first evaluation (the initial mean actions, inside) is the same as
# without it, the learning that follows from PPO's raw samples is not.
for clip in false true; do
    "$bin" train --algo ppo --env Hopper --steps 2048 --horizon 1024 --batch-size 256 \
        --hidden 16,16 --eval-every 1024 --eval-episodes 1 --clip-actions "$clip" --seed 0 \
        --run-dir "$tmp/clip-$clip" > /dev/null 2>&1 || fail "train --clip-actions $clip exits non-zero"
done
if grep -qx "clip-actions = true" "$tmp/clip-true/config.ini" \
    && [ "$(sed -n 2p "$tmp/clip-true/results.csv" | cut -d, -f2)" = \
         "$(sed -n 2p "$tmp/clip-false/results.csv" | cut -d, -f2)" ] \
    && [ "$(tail -n 1 "$tmp/clip-true/results.csv" | cut -d, -f2)" != \
         "$(tail -n 1 "$tmp/clip-false/results.csv" | cut -d, -f2)" ]; then
    pass "--clip-actions: in config.ini; the same first evaluation, a different run after it"
else
    fail "--clip-actions: $(cut -d, -f1-2 "$tmp/clip-true/results.csv" "$tmp/clip-false/results.csv" | tr '\n' ' ')"
fi
# --time-feature: the run's config keeps it, and evaluate and rollout --policy build the run's
# env with the feature (the policy reads obs_dim + 1 inputs), scoring its last evaluation.
"$bin" train --algo sac --env Pendulum --steps 600 --eval-every 300 --eval-episodes 2 \
    --learning-starts 200 --train-every 4 --batch-size 32 --hidden 32,32 --time-feature true \
    --seed 0 --run-dir "$tmp/tfrun" > /dev/null 2>&1 || fail "train --time-feature true exits non-zero"
"$bin" evaluate --run-dir "$tmp/tfrun" --episodes 2 --seed 1000000004 > "$tmp/tfev.csv" \
    2> /dev/null || fail "evaluate of a --time-feature run exits non-zero"
"$bin" rollout --policy "$tmp/tfrun" --episodes 2 --seed 1000000004 --out "$tmp/tfroll.csv" \
    2> /dev/null || fail "rollout --policy of a --time-feature run exits non-zero"
if msg=$(matches_last_eval "$tmp/tfrun/results.csv" "$tmp/tfev.csv") \
    && grep -qx "time-feature = true" "$tmp/tfrun/config.ini" \
    && grep -qx "train-every = 4" "$tmp/tfrun/config.ini" \
    && [ "$(cut -d, -f3 "$tmp/tfroll.csv")" = "$(cut -d, -f3 "$tmp/tfev.csv")" ]; then
    pass "--time-feature: in config.ini; $msg; rollout --policy the same returns"
else
    fail "--time-feature run: $msg; rollout $(cut -d, -f3 "$tmp/tfroll.csv" | tr '\n' ' ')"
fi
expect_error "rollout --policy RUN_DIR on another env" "trained on Pendulum" \
    rollout --policy "$tmp/normrun" --env Hopper --episodes 1
expect_error "rollout --policy RUN_DIR --noise gsde of a white-noise run" "explored with white noise" \
    rollout --policy "$tmp/normrun" --noise gsde --episodes 1
expect_error "rollout without --env" "--env is required" rollout --policy zero --episodes 1
# A run shorter than --checkpoint-every still ends with a checkpoint of its final state.
"$bin" evaluate --run-dir "$tmp/run2" --episodes 1 > /dev/null 2> "$tmp/ev2.err" \
    && grep -q "checkpoint at step 600" "$tmp/ev2.err" \
    && pass "a 600-step run (--checkpoint-every 30000) leaves its final checkpoint" \
    || fail "no final checkpoint: $(cat "$tmp/ev2.err")"
"$bin" train --algo random --env Pendulum --steps 200 --eval-every 200 --checkpoint-every 0 \
    --run-dir "$tmp/nockpt" > /dev/null 2>&1
expect_error "evaluate: no checkpoint" "checkpoint.pt" evaluate --run-dir "$tmp/nockpt"

# --- config sets: configs/<set>/<Env>.ini replaces configs/<Env>.ini, and an unknown set says
# which exist
mkdir -p "$tmp/cfgs/random/short" "$tmp/cfgs/random/other"
printf 'eval_episodes = 1\nsteps = 200\neval_every = 100\n' > "$tmp/cfgs/random/short/Pendulum.ini"
printf 'eval_episodes = 3\n' > "$tmp/cfgs/random/other/Pendulum.ini"
ACERAC_CONFIG_DIR="$tmp/cfgs" "$bin" train --algo random --env Pendulum --config-set short \
    --run-dir "$tmp/setrun" > /dev/null 2>&1 || fail "train --config-set exits non-zero"
grep -q "^eval-episodes = 1" "$tmp/setrun/config.ini" && grep -q "short/Pendulum.ini" "$tmp/setrun/config.ini" \
    && [ "$(cut -d, -f1 "$tmp/setrun/results.csv" | tail -n +2 | tr '\n' ' ')" = "0 100 200 " ] \
    && pass "--config-set short: its values run and config.ini names the file" \
    || fail "--config-set: $(cat "$tmp/setrun/config.ini")"
export ACERAC_CONFIG_DIR="$tmp/cfgs"
expect_error "unknown config set names the sets" "other, short" train --algo random --env Pendulum --config-set nope --run-dir "$tmp/e8"
expect_error "--config-set with --resume" "exclude each other" train --resume "$tmp/setrun" --config-set short
unset ACERAC_CONFIG_DIR

for d in e1 e2 e3 e4 e5 e6 e7 e8 e9; do [ -e "$tmp/$d" ] && fail "error run left folder $d"; done
pass "no run folder left by failed runs"

# --- replay: the recorded PyBullet episodes through the CLI (the recordings' files as they are)
data=$(dirname "$0")/../bullet/data
if "$bin" envs | grep -q '^Hopper'; then
    for e in Hopper Walker2D HalfCheetah Ant; do
        q=$(python3 -c "import csv;r=next(csv.DictReader(open('$data/$e/initial_joint_positions_seeds0-19.csv')));print(','.join(r[k] for k in r if k.startswith('q_')))")
        if "$bin" replay --env $e --qpos="$q" --actions "$data/$e/random_seed0_trajectory.csv" --out "$tmp/rep.csv" 2>/dev/null \
            && msg=$(python3 "$(dirname "$0")/compare_replay.py" "$tmp/rep.csv" "$data/$e/random_seed0_trajectory.csv" 1e-6); then
            pass "replay $e matches PyBullet: $msg"
        else fail "replay $e: $msg"; fi
    done
    expect_error "replay: wrong number of joint positions" "expected 3 joint positions" replay --env Hopper --qpos=0.1,0.2 --actions "$data/Hopper/random_seed0_trajectory.csv"
    expect_error "replay: bad joint position" "x1" replay --env Hopper --qpos=0.1,x1,0 --actions "$data/Hopper/random_seed0_trajectory.csv"
fi

# --- algos: the registry is the README's table of algorithms (a deleted or unlisted algorithm fails)
readme=$(dirname "$0")/../../README.md
listed=$(sed -n '/^## Algorithms/,/^## /p' "$readme" | grep -oE '^\| `[a-z0-9_]+`' | tr -d '|` ' | sort | tr '\n' ' ')
registered=$("$bin" algos --names | sort | tr '\n' ' ')
[ -n "$listed" ] && [ "$listed" = "$registered" ] && pass "acerac algos = the README's table ($registered)" \
    || fail "README lists '$listed', the registry has '$registered'"

# --- help
"$bin" --help | grep -q "train" && pass "--help lists subcommands" || fail "--help"
"$bin" train --algo random --env Pendulum --help | grep -q -- "--eval-every" && pass "train --help shows flags" || fail "train --help"

echo "$fails failure(s)"
[ $fails -eq 0 ]
