#!/usr/bin/env bash
# A write that fails, through the real CLI: under a file size limit (ulimit -f, no root needed) a
# checkpoint that outgrows it fails with EFBIG (SIGXFSZ is ignored, so the run is not killed
# mid-write). The run exits 1 with one line naming the file and the cause; the previous checkpoint
# and results.csv are intact; --resume with the limit lifted gives the uninterrupted run's
# results.csv.
# usage: test_write_failure.sh path/to/acerac
set -u
bin=$(readlink -f "${1:?usage: test_write_failure.sh path/to/acerac}")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }
# results.csv without the wall-time column (5): the rest must be identical.
strip_time() { cut -d, -f1-4,6- "$1"; }

# SAC with tiny networks: the checkpoint is mostly the replay, so it grows with the steps.
common=(--algo sac --env Pendulum --steps 2400 --eval-every 400 --eval-episodes 1
        --checkpoint-every 200 --log-every 200 --learning-starts 200 --buffer-size 5000
        --hidden 16,16 --batch-size 32 --seed 5)
"$bin" train "${common[@]}" --run-dir "$tmp/full" > /dev/null 2> "$tmp/full.err" &
full=$!
first_size=
while kill -0 $full 2> /dev/null && [ -z "$first_size" ]; do
    first_size=$(stat -c %s "$tmp/full/checkpoint.pt" 2> /dev/null)
    sleep 0.02
done
wait $full || fail "uninterrupted run failed: $(tail -2 "$tmp/full.err")"
full_size=$(stat -c %s "$tmp/full/checkpoint.pt")
# Between the first and the last checkpoint's size (ulimit -f counts KiB): an early checkpoint
# fits, a later one does not.
limit=$(((first_size + full_size) / 2048))
(ulimit -f $limit && exec "$bin" train "${common[@]}" --run-dir "$tmp/run") \
    > /dev/null 2> "$tmp/run.err"
rc=$?
want="error: cannot write $tmp/run/checkpoint.pt: File too large"
if [ $rc -eq 1 ] && [ "$(tail -1 "$tmp/run.err")" = "$want" ] \
    && [ "$(grep -ci "error" "$tmp/run.err")" -eq 1 ]; then
    pass "checkpoint past ulimit -f $limit (KiB; checkpoints of $first_size to $full_size bytes): exit 1, $(tail -1 "$tmp/run.err")"
else
    fail "limited run: exit $rc (want 1), stderr: $(grep -i error "$tmp/run.err" | head -3)"
fi
if [ -f "$tmp/run/checkpoint.pt" ] && [ "$(stat -c %s "$tmp/run/checkpoint.pt")" -le $((limit * 1024)) ]; then
    pass "the previous checkpoint is there ($(stat -c %s "$tmp/run/checkpoint.pt") bytes)"
else
    fail "no previous checkpoint: $(ls -l "$tmp/run")"
fi
ls "$tmp/run" | grep -q '\.tmp' && fail "a temporary file is left: $(ls "$tmp/run")"
[ -f "$tmp/run/DONE" ] && fail "DONE written by a failed run"
"$bin" evaluate --run-dir "$tmp/run" --episodes 1 > /dev/null 2> "$tmp/eval.err" \
    && pass "the previous checkpoint loads ($(grep -o 'step [0-9]*' "$tmp/eval.err" | head -1))" \
    || fail "previous checkpoint does not load: $(cat "$tmp/eval.err")"
# results.csv: whole rows, a prefix of the uninterrupted run's.
rows=$(grep -c '' "$tmp/run/results.csv")
if [ "$rows" -ge 2 ] && strip_time "$tmp/full/results.csv" | head -n "$rows" \
    | cmp -s - <(strip_time "$tmp/run/results.csv"); then
    pass "results.csv intact: $((rows - 1)) rows, equal to the uninterrupted run's first ones"
else
    fail "results.csv after the failure: $(tail -2 "$tmp/run/results.csv")"
fi
# Still limited, --resume fails the same way, at once, and changes nothing it had.
cp "$tmp/run/checkpoint.pt" "$tmp/kept.pt"
(ulimit -f $limit && exec "$bin" train --resume "$tmp/run") > /dev/null 2> "$tmp/again.err"
rc=$?
[ $rc -eq 1 ] && [ "$(tail -1 "$tmp/again.err")" = "$want" ] && cmp -s "$tmp/kept.pt" "$tmp/run/checkpoint.pt" \
    && pass "--resume under the same limit: exit 1 again, checkpoint unchanged" \
    || fail "--resume under the limit: exit $rc, $(tail -1 "$tmp/again.err")"
# The limit lifted: --resume continues exactly.
"$bin" train --resume "$tmp/run" > /dev/null 2> "$tmp/resume.err" \
    || fail "resume failed: $(tail -2 "$tmp/resume.err")"
if [ -f "$tmp/run/DONE" ] && strip_time "$tmp/full/results.csv" | cmp -s - <(strip_time "$tmp/run/results.csv"); then
    pass "--resume without the limit: results.csv equals the uninterrupted run's ($(grep -c . "$tmp/run/results.csv") rows)"
else
    fail "results differ after the resume"
    diff <(strip_time "$tmp/full/results.csv") <(strip_time "$tmp/run/results.csv") | head -6
fi

# A small file past the limit (config.ini of a fresh run under ulimit -f 0): one line, exit 1.
# (stderr through a pipe: a file there would be limited too)
(ulimit -f 0 && exec "$bin" train --algo random --env Pendulum --steps 100 --run-dir "$tmp/zero") \
    2>&1 > /dev/null | cat > "$tmp/zero.err"
rc=${PIPESTATUS[0]}
[ $rc -eq 1 ] && [ "$(cat "$tmp/zero.err")" = "error: cannot write $tmp/zero/config.ini: File too large" ] \
    && pass "config.ini past ulimit -f 0: exit 1, $(cat "$tmp/zero.err")" \
    || fail "ulimit -f 0: exit $rc, $(cat "$tmp/zero.err")"

echo "$fails failure(s)"
[ $fails -eq 0 ]
