#!/usr/bin/env bash
# Checkpoints and resume through the real CLI: kill -9 at a random point then --resume gives the
# uninterrupted run's results.csv (no gap, no duplicate, same numbers); SIGTERM writes a
# checkpoint; truncated and mismatched checkpoints are rejected.
# usage: test_resume.sh path/to/acerac
set -u
bin=${1:?usage: test_resume.sh path/to/acerac}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }
# results.csv without the wall-time column (5): the rest must be identical.
strip_time() { cut -d, -f1-4,6- "$1"; }

# name steps algo env extra-flags...: evaluations every steps/5, checkpoints every steps/10.
check_kill_resume() {
    local name=$1 steps=$2; shift 2
    local common=(--steps $steps --eval-every $((steps / 5)) --eval-episodes 2
                  --checkpoint-every $((steps / 10)) --seed 11 "$@")
    "$bin" train "${common[@]}" --run-dir "$tmp/$name-full" > /dev/null 2>&1 || { fail "$name: full run failed"; return; }
    "$bin" train "${common[@]}" --run-dir "$tmp/$name-killed" > /dev/null 2>&1 &
    local pid=$!
    # Kill once the first checkpoint exists, at a random moment after it.
    for _ in $(seq 1 600); do [ -f "$tmp/$name-killed/checkpoint.pt" ] && break; sleep 0.05; done
    sleep "0.$((RANDOM % 10))"
    kill -9 $pid 2> /dev/null; wait $pid 2> /dev/null
    if [ -f "$tmp/$name-killed/DONE" ]; then
        echo "note: $name finished before the kill; resuming is a no-op"
    fi
    local tries=0
    until [ -f "$tmp/$name-killed/DONE" ] || [ $tries -ge 3 ]; do
        "$bin" train --resume "$tmp/$name-killed" > "$tmp/$name-resume.log" 2>&1 || { fail "$name: resume failed: $(tail -1 "$tmp/$name-resume.log")"; return; }
        tries=$((tries + 1))
    done
    if strip_time "$tmp/$name-full/results.csv" | cmp -s - <(strip_time "$tmp/$name-killed/results.csv"); then
        pass "$name: kill -9 + --resume reproduces results.csv ($(grep -c . "$tmp/$name-full/results.csv") rows)"
    else
        fail "$name: results differ after kill -9 + resume"
        diff <(strip_time "$tmp/$name-full/results.csv") <(strip_time "$tmp/$name-killed/results.csv") | head -6
    fi
    # The wall time runs on across the resume instead of starting again from zero.
    if awk -F, 'NR > 2 && $5 + 0 < prev { bad = 1 } NR > 1 { prev = $5 + 0 } END { exit bad }' \
        "$tmp/$name-killed/results.csv"; then
        pass "$name: wall_time_s never decreases across the resume"
    else
        fail "$name: wall_time_s decreases: $(cut -d, -f1,5 "$tmp/$name-killed/results.csv" | tr '\n' ' ')"
    fi
    # train.log keeps what was logged before the kill: every evaluation of the full run is there.
    local missing
    missing=$(comm -23 <(grep -o 'eval @ .*' "$tmp/$name-full/train.log" | sort -u) \
                       <(grep -o 'eval @ .*' "$tmp/$name-killed/train.log" | sort -u) | head -2)
    [ -z "$missing" ] && pass "$name: train.log has every evaluation after kill -9" \
        || fail "$name: train.log lost lines at the kill: $missing"
}

check_kill_resume random-pendulum 400000 --algo random --env Pendulum
if "$bin" envs | grep -q '^Hopper'; then
    check_kill_resume random-hopper 100000 --algo random --env Hopper
fi
for algo in sac acerac ppo acer; do
    if "$bin" train --algo $algo --env Pendulum --help > /dev/null 2>&1; then
        extra=()
        steps=2000
        case $algo in
            sac | acer | acerac) extra=(--learning-starts 300 --buffer-size 5000) ;;
            # PPO runs ~8000 steps/s: long enough that the kill lands before the end.
            ppo) extra=(--horizon 256); steps=20000 ;;
        esac
        check_kill_resume "$algo-pendulum" $steps --algo $algo --env Pendulum "${extra[@]}"
    fi
done
# ACERAC's noise-value critic variant: its W(s, u) network and optimiser are checkpointed too.
check_kill_resume acerac-noise-value-pendulum 2000 --algo acerac --env Pendulum \
    --critic noise-value --window-length 2 --learning-starts 300 --buffer-size 5000

# SIGTERM: checkpoint written, exit 130, resumable.
"$bin" train --algo random --env Pendulum --steps 100000000 --eval-every 10000 --checkpoint-every 0 \
    --run-dir "$tmp/term" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 200); do [ -f "$tmp/term/results.csv" ] && break; sleep 0.05; done
sleep 2; kill -TERM $pid; wait $pid; rc=$?
[ $rc -eq 130 ] && [ -f "$tmp/term/checkpoint.pt" ] && [ ! -f "$tmp/term/DONE" ] \
    && pass "SIGTERM writes a checkpoint and exits 130" || fail "SIGTERM: rc=$rc, checkpoint $(ls "$tmp/term")"
# Resumed after more than 2 s of training, the rows written next carry on from the checkpoint's
# wall time (a clock started again at zero would write well under 2 s: a row every 10k steps).
rows=$(grep -c . "$tmp/term/results.csv")
last_time=$(tail -n 1 "$tmp/term/results.csv" | cut -d, -f5)
"$bin" train --resume "$tmp/term" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 200); do [ "$(grep -c . "$tmp/term/results.csv")" -gt "$rows" ] && break; sleep 0.05; done
kill -TERM $pid; wait $pid
next_time=$(sed -n "$((rows + 1))p" "$tmp/term/results.csv" | cut -d, -f5)
awk -v a="$last_time" -v b="$next_time" 'BEGIN { exit !(b != "" && b + 0 >= a + 0 && b + 0 >= 2) }' \
    && pass "wall_time_s runs on after a resume ($last_time s, then $next_time s)" \
    || fail "wall_time_s after the resume: $last_time s before it, then '$next_time' s"
# A signal inside a long update (1000 envs x 50 gradient steps each, several seconds) is honoured
# within the grace of 2 s, without a checkpoint of the half-done update; the one before it stays.
"$bin" train --algo td3 --env Pendulum --steps 4000 --num-envs 1000 --gradient-steps 50 \
    --learning-starts 1000 --batch-size 16 --hidden 16,16 --eval-every 100000 --eval-episodes 1 \
    --checkpoint-every 1000 --update-threads 1 --run-dir "$tmp/long" > /dev/null 2>&1 &
pid=$!
# The checkpoint at step 1000 follows the first update (50,000 gradient steps): seconds alone, but
# a loaded machine takes much longer, so wait up to 3 min for it.
for _ in $(seq 1 3600); do [ -f "$tmp/long/checkpoint.pt" ] && break; sleep 0.05; done
sleep 0.5; kill -TERM $pid; sent=$(date +%s%N)
wait $pid; rc=$?
took=$(awk -v a="$sent" -v b="$(date +%s%N)" 'BEGIN { printf "%.1f", (b - a) / 1e9 }')
if [ $rc -eq 130 ] && awk -v t="$took" 'BEGIN { exit !(t < 6) }' &&
    grep -q "signal 15 waited 2 s: stopped at once, mid-way through step 2000, without a checkpoint; continue from the last one" "$tmp/long/train.log"; then
    pass "SIGTERM in a long update: stopped $took s later, the checkpoint at 1000 kept"
else
    fail "SIGTERM in a long update: rc=$rc after $took s; $(tail -2 "$tmp/long/train.log")"
fi
# The resume line (and the progress lines after it) show the last kept evaluation, not 0.0.
want=$(sed -n "${rows}p" "$tmp/term/results.csv" | awk -F, '{ printf "%.1f", $2 }')
grep -q "resumed from .* (last eval $want)" "$tmp/term/train.log" \
    && pass "the resumed run shows the last evaluation ($want)" \
    || fail "resume line: want last eval $want, got: $(grep 'resumed from' "$tmp/term/train.log")"

# Truncated checkpoint: a clear error, exit 2.
run=$tmp/random-pendulum-killed
cp -r "$run" "$tmp/trunc"; rm -f "$tmp/trunc/DONE"
head -c 1000 "$run/checkpoint.pt" > "$tmp/trunc/checkpoint.pt"
"$bin" train --resume "$tmp/trunc" > /dev/null 2> "$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "corrupt or truncated checkpoint" "$tmp/err" \
    && pass "truncated checkpoint rejected" || fail "truncated checkpoint: rc=$rc $(cat "$tmp/err")"

# A checkpoint of another run (other algo/env) is rejected.
if [ -d "$tmp/random-hopper-killed" ]; then
    cp -r "$run" "$tmp/mismatch"; rm -f "$tmp/mismatch/DONE"
    cp "$tmp/random-hopper-killed/checkpoint.pt" "$tmp/mismatch/checkpoint.pt"
    "$bin" train --resume "$tmp/mismatch" > /dev/null 2> "$tmp/err"; rc=$?
    [ $rc -eq 2 ] && grep -q "is for --algo random --env Hopper" "$tmp/err" \
        && pass "mismatched checkpoint rejected" || fail "mismatched checkpoint: rc=$rc $(cat "$tmp/err")"
fi
"$bin" train --resume "$tmp/nowhere" > /dev/null 2> "$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "not a run folder" "$tmp/err" && pass "--resume of a non-run rejected" || fail "--resume nowhere: rc=$rc"

echo "$fails failure(s)"
[ $fails -eq 0 ]
