#!/usr/bin/env bash
# Robustness through the real CLI: one process per run folder (a second train, --resume or sweep
# task exits 2 naming the holder's pid; kill -9 leaves no blocking lock), malformed CSV rows
# rejected with FILE:LINE, absurd sizes refused at once with the memory estimate, damaged, crafted
# and odd checkpoints rejected in one line naming the last good one.
# usage: test_robust_cli.sh path/to/acerac
set -u
bin=$(readlink -f "${1:?usage: test_robust_cli.sh path/to/acerac}")
root=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -9 "$p" 2> /dev/null; done; rm -rf "$tmp"; }
trap cleanup EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }

# expect_error "description" "needle" args...: exit code 2, one line on stderr naming needle.
expect_error() {
    local what=$1 needle=$2; shift 2
    local t0=$SECONDS
    "$bin" "$@" > "$tmp/out" 2> "$tmp/err"; local rc=$?
    if [ $rc -ne 2 ]; then fail "$what: exit $rc, want 2: $(head -3 "$tmp/err")"; return; fi
    if ! grep -qF -- "$needle" "$tmp/err"; then fail "$what: stderr lacks '$needle': $(cat "$tmp/err")"; return; fi
    if [ "$(grep -c . "$tmp/err")" -ne 1 ]; then fail "$what: want one error line, got: $(cat "$tmp/err")"; return; fi
    pass "$what ($((SECONDS - t0)) s): $(cat "$tmp/err")"
}

# wait_for FILE: up to 60 s.
wait_for() { for _ in $(seq 1 600); do [ -s "$1" ] && return 0; sleep 0.1; done; return 1; }

# --- run-folder lock
long=(--algo random --env Pendulum --steps 100000000 --eval-every 1000000 --eval-episodes 1
      --checkpoint-every 2000 --seed 1)
"$bin" train "${long[@]}" --run-dir "$tmp/run" > "$tmp/first.log" 2>&1 &
first=$!; pids+=($first)
wait_for "$tmp/run/checkpoint.pt" || fail "first training wrote no checkpoint: $(cat "$tmp/first.log")"
[ "$(cat "$tmp/run/.lock" 2> /dev/null)" = "$first" ] && pass "lock file holds the training's pid" \
    || fail "lock file: '$(cat "$tmp/run/.lock" 2> /dev/null)', want $first"
expect_error "second --resume on a running folder" "in use by process $first" train --resume "$tmp/run"
expect_error "second train --run-dir on a running folder" "in use by process $first" \
    train "${long[@]}" --run-dir "$tmp/run"
# evaluate only reads (checkpoint.pt is replaced atomically): allowed while training runs.
"$bin" evaluate --run-dir "$tmp/run" --episodes 1 > /dev/null 2> "$tmp/eval.err" \
    && pass "evaluate reads a running folder" || fail "evaluate on a running folder: $(cat "$tmp/eval.err")"
# A sweep task on the folder in use: that task fails with exit 2 and the holder's pid in its log.
mkdir -p "$tmp/sweep/Pendulum/random"
ln -s "$tmp/run" "$tmp/sweep/Pendulum/random/seed1"
"$root/scripts/sweep" --algos random --envs Pendulum --seeds 1 --bin "$bin" --out "$tmp/sweep" \
    -- --steps 1000 > "$tmp/sweep.out" 2>&1
if grep -q "FAILED (exit 2)" "$tmp/sweep.out" && grep -q "in use by process $first" "$tmp/sweep/logs/"*; then
    pass "sweep task on a folder in use fails with exit 2 naming pid $first"
else
    fail "sweep on a folder in use: $(cat "$tmp/sweep.out") $(cat "$tmp/sweep/logs/"* 2> /dev/null | tail -3)"
fi
kill -0 $first 2> /dev/null && pass "the first training is still running" || fail "the first training died"
# kill -9: the stale lock file never blocks; the resumed run holds the lock.
kill -9 $first; wait $first 2> /dev/null
[ -f "$tmp/run/.lock" ] && pass "stale lock file left by kill -9" || fail "no lock file after kill -9"
# Two --resume started together (as first reported): exactly one runs, the other exits 2 at once
# naming the first's pid.
"$bin" train --resume "$tmp/run" > "$tmp/resume1.log" 2>&1 &
r1=$!; pids+=($r1)
"$bin" train --resume "$tmp/run" > "$tmp/resume2.log" 2>&1 &
r2=$!; pids+=($r2)
for _ in $(seq 1 300); do
    grep -q "resumed from" "$tmp/resume1.log" "$tmp/resume2.log" && ! kill -0 $r1 2> /dev/null && break
    grep -q "resumed from" "$tmp/resume1.log" "$tmp/resume2.log" && ! kill -0 $r2 2> /dev/null && break
    sleep 0.1
done
if kill -0 $r1 2> /dev/null; then alive=$r1 dead=$r2 dead_log=$tmp/resume2.log
else alive=$r2 dead=$r1 dead_log=$tmp/resume1.log; fi
wait $dead; rc=$?
if [ $rc -eq 2 ] && grep -q "in use by process $alive" "$dead_log" && [ "$(grep -c . "$dead_log")" -eq 1 ] \
    && kill -0 $alive 2> /dev/null && [ "$(cat "$tmp/run/.lock")" = "$alive" ]; then
    pass "two --resume together after kill -9: one runs (pid $alive), the other exits 2 naming it"
else
    fail "two --resume together: loser exit $rc: $(cat "$dead_log"); $(cat "$tmp/resume1.log" "$tmp/resume2.log" | tail -3)"
fi
kill -TERM $alive; wait $alive; rc=$?
[ $rc -eq 130 ] && pass "resumed run stops on SIGTERM with exit 130" || fail "resumed run exit $rc"

# --- malformed rows
if "$bin" envs | grep -q '^Hopper'; then
    printf 'a_0,a_1,a_2\n0.1,0,0\n0.2,0,0\n' > "$tmp/ok.csv"
    "$bin" replay --env Hopper --qpos=0,0,0 --actions "$tmp/ok.csv" > /dev/null 2> "$tmp/rep.err" \
        && grep -q "replayed 2 of 2" "$tmp/rep.err" && pass "replay of a good actions CSV" \
        || fail "replay good: $(cat "$tmp/rep.err")"
fi
printf 'step,a_0,x\n1,0.1,0\n2,0.2\n' > "$tmp/short.csv"
expect_error "replay: a row with fewer fields" "$tmp/short.csv:3: 2 fields, the header has 3" \
    replay --env Pendulum --qpos=0 --actions "$tmp/short.csv"
printf 'a_0\n0.1\nabc\n' > "$tmp/word.csv"
expect_error "replay: a non-numeric action" "$tmp/word.csv:3: column 'a_0': 'abc' is not a number" \
    replay --env Pendulum --qpos=0 --actions "$tmp/word.csv"
printf 'a_0\n0.1\nnan\n' > "$tmp/nan.csv"
expect_error "replay: a non-finite action" "$tmp/nan.csv:3: column 'a_0': 'nan' is not finite" \
    replay --env Pendulum --qpos=0 --actions "$tmp/nan.csv"
printf 'a_0,a_0\n0.1,0.2\n' > "$tmp/dup.csv"
expect_error "replay: a column given twice" "$tmp/dup.csv:1: column 'a_0' given twice" \
    replay --env Pendulum --qpos=0 --actions "$tmp/dup.csv"
# Resuming with a results.csv or progress.csv that is not what the run wrote before its checkpoint
# (docs/training.md#resume-checks): refused naming the first line that differs, files untouched.
"$bin" train --algo random --env Pendulum --steps 3000 --eval-every 500 --eval-episodes 1 \
    --checkpoint-every 1000 --log-every 250 --run-dir "$tmp/badres" > /dev/null 2>&1 || fail "small random run"
rm -f "$tmp/badres/DONE"
for f in results.csv progress.csv checkpoint.pt; do cp "$tmp/badres/$f" "$tmp/$f.good"; done
# tamper FILE AWK: FILE rewritten by an awk program.
tamper() { awk "$2" "$tmp/$1.good" > "$tmp/badres/$1"; cp "$tmp/badres/$1" "$tmp/tampered"; }
check_tampered() {  # what, file, needle
    expect_error "resume: $1" "$3" train --resume "$tmp/badres"
    cmp -s "$tmp/badres/$2" "$tmp/tampered" && pass "$1: $2 is left as it was" || fail "$1: $2 was changed"
    cp "$tmp/$2.good" "$tmp/badres/$2"
}
differs="differs from the line the run wrote before its checkpoint"
tamper results.csv 'BEGIN{FS=OFS=","} NR==3{$1="nan"} 1'
check_tampered "results.csv time_step nan" results.csv "$tmp/badres/results.csv:3: $differs"
tamper results.csv 'NR==3{print} 1'
check_tampered "results.csv row given twice" results.csv "$tmp/badres/results.csv:4: $differs"
tamper results.csv 'NR!=3'
check_tampered "results.csv row deleted" results.csv "$tmp/badres/results.csv:3: $differs"
tamper results.csv 'NR==1'
check_tampered "results.csv header only" results.csv "fewer than the"
tamper progress.csv 'BEGIN{FS=OFS=","} NR==4{$2=$2+1} 1'
check_tampered "progress.csv value changed" progress.csv "$tmp/badres/progress.csv:4: $differs"
# A checkpoint of step 2000 (the previous one): the rows after it, and a torn one, are cut and
# computed again, equal to the first run's.
cp "$tmp/badres/checkpoint.prev.pt" "$tmp/badres/checkpoint.pt"
printf '12,oops\n99' >> "$tmp/badres/results.csv"
if "$bin" train --resume "$tmp/badres" > /dev/null 2> "$tmp/err" &&
    [ "$(cut -d, -f1-4 "$tmp/badres/results.csv")" = "$(cut -d, -f1-4 "$tmp/results.csv.good")" ]; then
    pass "resume from step 2000: later rows (one torn) cut, recomputed equal"
else
    fail "resume from step 2000: $(cat "$tmp/err") $(diff "$tmp/badres/results.csv" "$tmp/results.csv.good")"
fi

# A plugin that registers nothing (any shared library) is refused, not silently accepted.
printf 'int acerac_test_nothing = 1;\n' | g++ -shared -fPIC -x c++ - -o "$tmp/empty.so"
expect_error "--plugin registering nothing" "--plugin '$tmp/empty.so' registers no algorithm and no env" \
    --plugin "$tmp/empty.so" algos

# A config that is not a file: a directory would read as empty and run on defaults.
mkdir -p "$tmp/confdir"
expect_error "--config DIR" "cannot read config file '$tmp/confdir': not a regular file" \
    train --config "$tmp/confdir" --run-dir "$tmp/confrun"
[ -e "$tmp/confrun" ] && fail "--config DIR created a run folder"

# An empty config file says so, instead of only that --algo is missing.
: > "$tmp/empty.ini"
expect_error "--config an empty file" "neither the command line nor $tmp/empty.ini gives it (the file is empty)" \
    train --config "$tmp/empty.ini"
mkdir -p "$tmp/emptyrun" && : > "$tmp/emptyrun/config.ini"
expect_error "--resume a folder with an empty config.ini" \
    "--resume: $tmp/emptyrun/config.ini names no algo (the file is empty)" train --resume "$tmp/emptyrun"

# Temporary files that a kill -9 during an atomic write leaves (NAME.tmp<pid>, checkpoint.pt.tmp)
# are removed when the next process takes the folder's lock; other files stay.
"$bin" train --algo random --env Pendulum --steps 400 --eval-every 200 --checkpoint-every 200 \
    --run-dir "$tmp/stale" > /dev/null 2>&1 && rm "$tmp/stale/DONE"
touch "$tmp/stale/progress.csv.tmp4242" "$tmp/stale/checkpoint.pt.tmp" "$tmp/stale/notes.tmpx"
"$bin" train --resume "$tmp/stale" > /dev/null 2>&1
if [ ! -e "$tmp/stale/progress.csv.tmp4242" ] && [ ! -e "$tmp/stale/checkpoint.pt.tmp" ] &&
    [ -e "$tmp/stale/notes.tmpx" ]; then
    pass "stale temporary files removed on resume, other files kept"
else
    fail "stale temporary files: $(ls "$tmp/stale")"
fi

# A resume onto a read-only filesystem is a failed write (exit 1), not bad input (2). Needs root
# for the mount (CI runs as root).
mkdir -p "$tmp/ro"
if mount -t tmpfs -o size=20m none "$tmp/ro" 2> /dev/null; then
    "$bin" train --algo random --env Pendulum --steps 400 --eval-every 200 --checkpoint-every 200 \
        --run-dir "$tmp/ro/run" > /dev/null 2>&1 && rm "$tmp/ro/run/DONE"
    mount -o remount,ro "$tmp/ro"
    "$bin" train --resume "$tmp/ro/run" > /dev/null 2> "$tmp/err"; rc=$?
    umount "$tmp/ro"
    [ $rc -eq 1 ] && grep -q "Read-only file system" "$tmp/err" && [ "$(grep -c . "$tmp/err")" -eq 1 ] \
        && pass "resume on a read-only filesystem: exit 1, $(cat "$tmp/err")" \
        || fail "resume on a read-only filesystem: exit $rc, $(cat "$tmp/err")"
else
    echo "note: not root, the read-only resume is not tried"
fi

# --- absurd sizes: refused before anything is built or written
if "$bin" envs | grep -q '^Hopper'; then
    expect_error "--num-envs 100000 on Hopper" "needs about" \
        train --algo sac --env Hopper --num-envs 100000 --run-dir "$tmp/big1"
    grep -q "100005 envs x" "$tmp/err" && pass "the estimate names the envs and the measured size" \
        || fail "num-envs estimate: $(cat "$tmp/err")"
fi
expect_error "--num-envs 1e9 on Pendulum" "--num-envs 1000000000" \
    train --algo random --env Pendulum --num-envs 1000000000 --run-dir "$tmp/big2"
expect_error "huge --buffer-size" "--buffer-size 100000000000000: the replay needs about" \
    train --algo sac --env Pendulum --buffer-size 100000000000000 --run-dir "$tmp/big3"
expect_error "huge --batch-size" "--batch-size 1000000000000: a minibatch needs about" \
    train --algo sac --env Pendulum --batch-size 1000000000000 --run-dir "$tmp/big4"
expect_error "huge --hidden" "(--hidden) needs about" \
    train --algo sac --env Pendulum --hidden 100000000,100000000 --run-dir "$tmp/big5"
expect_error "huge --horizon" "--horizon" \
    train --algo ppo --env Pendulum --horizon 100000000000000 --run-dir "$tmp/big6"
for d in big1 big2 big3 big4 big5 big6; do
    [ -e "$tmp/$d" ] && fail "$d: a run folder was created"
done

# --- checkpoints damaged in every way (docs/checkpoints.md#checks): `train --resume` and
# `evaluate` exit 2 with one line naming the last good checkpoint, and never crash
"$bin" train --algo sac --env Pendulum --steps 600 --eval-every 300 --eval-episodes 1 \
    --checkpoint-every 300 --learning-starts 100 --buffer-size 1000 --hidden 32,32 \
    --run-dir "$tmp/ck" > /dev/null 2>&1 || fail "small sac run failed"
rm "$tmp/ck/DONE"
cp "$tmp/ck/checkpoint.pt" "$tmp/good.pt"
cp "$tmp/ck/results.csv" "$tmp/good_results.csv"
[ ! -f "$tmp/ck/progress.csv" ] || fail "the 600-step run wrote progress.csv (--log-every 1000)"
# damage KIND SEED: checkpoint.pt from good.pt, damaged one way (resealed: the checksum made
# consistent again, so the damage reaches the checks behind it).
damage() {
    python3 - "$tmp/good.pt" "$tmp/ck/checkpoint.pt" "$1" "$2" << 'PYEOF'
import json, random, struct, sys, zlib
src, dst, kind, seed = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
rng = random.Random(seed)
b = bytearray(open(src, "rb").read())
def reseal(x):
    return x[:-4] + struct.pack("<I", zlib.crc32(bytes(x[:-4])))
n = struct.unpack_from("<Q", b)[0]
header = json.loads(b[8:8 + n])
if kind == "bits":
    for _ in range(3):
        b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
elif kind == "bytes":
    at = rng.randrange(len(b) - 8)
    b[at:at + 8] = bytes(rng.randrange(256) for _ in range(8))
elif kind == "cut":
    b = b[:rng.randrange(len(b))]
elif kind == "empty":
    b = b""
elif kind in ("shape", "offsets", "dtype"):
    name = rng.choice(sorted(k for k in header if k not in ("__metadata__", "crc32")))
    if kind == "shape":
        header[name]["shape"] = [10**12] + header[name]["shape"]
    elif kind == "offsets":
        header[name]["data_offsets"][1] += 8
    else:
        header[name]["dtype"] = "Q99"
    text = json.dumps(header).encode()
    b = reseal(bytearray(struct.pack("<Q", len(text)) + text + b[8 + n:]))
elif kind == "nan":
    names = sorted(k for k in header if k.startswith("agent/learner/actor/"))
    begin = header[names[0]]["data_offsets"][0]
    struct.pack_into("<f", b, 8 + n + begin, float("nan"))
    b = reseal(b)
open(dst, "wb").write(b)
PYEOF
}
way_back="the last good checkpoint is $tmp/ck/checkpoint.prev.pt (step 300)"
for kind in bits bytes cut empty shape offsets dtype nan; do
    for seed in 1 2; do
        damage $kind $seed
        expect_error "resume: checkpoint damaged ($kind, seed $seed)" "$way_back" train --resume "$tmp/ck"
    done
done
damage bits 3
expect_error "evaluate: damaged checkpoint" "$way_back" evaluate --run-dir "$tmp/ck"
cp "$root/tests/robust/corpus/checkpoint/torchscript_class_constant.pt" "$tmp/ck/checkpoint.pt"
expect_error "resume: a torch-zip checkpoint of an older acerac" "is in the torch-zip format" \
    train --resume "$tmp/ck"
rm "$tmp/ck/checkpoint.pt" && mkfifo "$tmp/ck/checkpoint.pt"
expect_error "resume: checkpoint.pt is a FIFO" "not a regular file; $way_back" train --resume "$tmp/ck"
rm "$tmp/ck/checkpoint.pt" && ln -s /dev/zero "$tmp/ck/checkpoint.pt"
expect_error "resume: checkpoint.pt links to /dev/zero" "not a regular file" train --resume "$tmp/ck"
rm "$tmp/ck/checkpoint.pt" && mkdir "$tmp/ck/checkpoint.pt"
expect_error "resume: checkpoint.pt is a folder" "not a regular file" train --resume "$tmp/ck"
rmdir "$tmp/ck/checkpoint.pt"
# The way back works: the previous checkpoint resumes and recomputes the same rows.
cp "$tmp/ck/checkpoint.prev.pt" "$tmp/ck/checkpoint.pt"
if "$bin" train --resume "$tmp/ck" > /dev/null 2> "$tmp/err" &&
    [ "$(cut -d, -f1-4 "$tmp/ck/results.csv")" = "$(cut -d, -f1-4 "$tmp/good_results.csv")" ]; then
    pass "resumed from checkpoint.prev.pt (step 300): results.csv equals the first run's"
else
    fail "resume from checkpoint.prev.pt: $(cat "$tmp/err"); $(diff "$tmp/ck/results.csv" "$tmp/good_results.csv")"
fi
rm -f "$tmp/ck/DONE"
cp "$tmp/good.pt" "$tmp/ck/checkpoint.pt"
cp "$tmp/good_results.csv" "$tmp/ck/results.csv"  # the file that checkpoint recorded
ACERAC_AVAILABLE_MEMORY=10000 "$bin" train --resume "$tmp/ck" > /dev/null 2> "$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "checkpoint $tmp/ck/checkpoint.pt needs about" "$tmp/err" && [ "$(grep -c . "$tmp/err")" -eq 1 ] \
    && pass "resume: checkpoint larger than the available memory: $(cat "$tmp/err")" \
    || fail "memory check of a checkpoint: exit $rc $(cat "$tmp/err")"
"$bin" train --resume "$tmp/ck" > /dev/null 2>&1 && pass "the intact checkpoint resumes" || fail "intact checkpoint does not resume"

# A huge --episodes streams its rows in batches at a steady memory (once it read 4294967297 as 1
# env slot, printed garbage rows and crashed): after 4 s the rows so far are well-formed.
(ulimit -v 6291456; timeout -s TERM 4 "$bin" evaluate --run-dir "$tmp/ck" --episodes 4294967297 \
    > "$tmp/many.csv" 2> "$tmp/err"); rc=$?
# (Batches of 100: a policy's batched products round by the batch size, so compare with 100.)
"$bin" evaluate --run-dir "$tmp/ck" --episodes 100 2> /dev/null | head -4 > "$tmp/three.csv"
rows=$(($(wc -l < "$tmp/many.csv") - 1))
if [ $rc -eq 124 ] && [ $rows -ge 100 ] && [ "$(head -4 "$tmp/many.csv")" = "$(cat "$tmp/three.csv")" ] &&
    ! sed '$d' "$tmp/many.csv" |  # (the last row may be cut by the signal)
    grep -vqE '^(episode,seed,return,length|[0-9]+,[0-9]+,-?[0-9.e+-]+,[0-9]+)$'; then
    pass "evaluate --episodes 4294967297: $rows well-formed rows in 4 s, the first three as --episodes 100's"
else
    fail "evaluate --episodes 4294967297: exit $rc, $rows rows, $(head -c 300 "$tmp/err")"
fi

echo "$fails failure(s)"
[ $fails -eq 0 ]
