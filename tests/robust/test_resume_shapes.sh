#!/usr/bin/env bash
# Resume in every shape: kill -9 at five points of one run, each followed by --resume, gives the
# uninterrupted run's results.csv; for SAC on Hopper with two envs stepped by two threads, and for
# PPO on Hopper with two envs and checkpoints in the middle of its rollouts; both with observation
# and reward normalisation on, whose running statistics must continue exactly. The points are steps
# drawn from a fixed seed; a run is killed once its progress.csv reaches the point (so a little
# after it, wherever the loop then is).
# usage: test_resume_shapes.sh path/to/acerac
set -u
bin=$(readlink -f "${1:?usage: test_resume_shapes.sh path/to/acerac}")
tmp=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -9 $pid 2> /dev/null; rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }
strip_time() { cut -d, -f1-4,6- "$1"; }  # results.csv without wall_time_s

if ! "$bin" envs | grep -q '^Hopper'; then
    echo "skipped: no Hopper (Bullet) in this build"
    exit 0
fi

# Waits until run $1's progress.csv reaches step $2 while process $3 lives; 1 if it ended first.
wait_for_step() {
    local last
    while kill -0 "$3" 2> /dev/null; do
        last=$(tail -n 1 "$1/progress.csv" 2> /dev/null | cut -d, -f1)
        [[ $last =~ ^[0-9]+$ ]] && [ "$last" -ge "$2" ] && return 0
        sleep 0.05
    done
    return 1
}

# name steps flags...: the uninterrupted run, then the same run killed at five seeded points.
check_five_kills() {
    local name=$1 steps=$2; shift 2
    local flags=(--steps "$steps" "$@")
    "$bin" train "${flags[@]}" --run-dir "$tmp/$name-full" > /dev/null 2> "$tmp/$name-full.err" \
        || { fail "$name: uninterrupted run failed: $(tail -2 "$tmp/$name-full.err")"; return; }
    RANDOM=14  # the points: five steps in the run's last 80 %, sorted
    local points
    points=$(for _ in 1 2 3 4 5; do echo $((steps / 5 + (RANDOM * 32768 + RANDOM) % (steps * 4 / 5))); done | sort -n)
    local run=$tmp/$name-killed killed=() k=0
    "$bin" train "${flags[@]}" --run-dir "$run" > /dev/null 2> "$tmp/$name-0.err" &
    pid=$!
    for point in $points; do
        k=$((k + 1))
        if wait_for_step "$run" "$point" $pid; then
            kill -9 $pid 2> /dev/null
            wait $pid 2> /dev/null
            killed+=("$(tail -n 1 "$run/progress.csv" | cut -d, -f1)")
        else
            wait $pid 2> /dev/null
            fail "$name: the run ended before kill $k at step $point: $(tail -1 "$tmp/$name-$((k - 1)).err")"
            return
        fi
        "$bin" train --resume "$run" > /dev/null 2> "$tmp/$name-$k.err" &
        pid=$!
        # Kill only once the resumed run has truncated progress.csv to its checkpoint (or, killed
        # before its first checkpoint, has started afresh).
        while kill -0 $pid 2> /dev/null && ! grep -q "resumed from\|eval @ 0 steps" "$tmp/$name-$k.err"; do
            sleep 0.02
        done
    done
    wait $pid
    local rc=$?
    pid=
    [ $rc -eq 0 ] && [ -f "$run/DONE" ] || { fail "$name: last resume: exit $rc: $(tail -2 "$tmp/$name-$k.err")"; return; }
    local resumed
    resumed=$(grep -ho "resumed from .* at step [0-9]*" "$tmp/$name-"[1-5].err | grep -o '[0-9]*$' | tr '\n' ' ')
    if strip_time "$tmp/$name-full/results.csv" | cmp -s - <(strip_time "$run/results.csv"); then
        pass "$name: killed at steps ${killed[*]} (points $(echo $points)), resumed at ${resumed}: results.csv equals the uninterrupted run's ($(grep -c . "$run/results.csv") rows)"
    else
        fail "$name: results differ after kills at ${killed[*]} (resumed at ${resumed})"
        diff <(strip_time "$tmp/$name-full/results.csv") <(strip_time "$run/results.csv") | head -6
    fi
}

check_five_kills sac-hopper 4000 --algo sac --env Hopper --num-envs 2 --env-threads 2 \
    --eval-every 1000 --eval-episodes 2 --checkpoint-every 400 --log-every 50 \
    --learning-starts 500 --buffer-size 10000 --hidden 32,32 --batch-size 64 --seed 3 \
    --normalize-obs true --normalize-reward true
# Rollouts of 2 x 256 steps; checkpoints every 300 steps fall inside them.
check_five_kills ppo-hopper 6000 --algo ppo --env Hopper --num-envs 2 --env-threads 2 \
    --horizon 256 --eval-every 1500 --eval-episodes 2 --checkpoint-every 300 --log-every 50 \
    --hidden 32,32 --seed 3 --normalize-obs true --normalize-reward true

echo "$fails failure(s)"
[ $fails -eq 0 ]
