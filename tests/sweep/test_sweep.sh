#!/usr/bin/env bash
# scripts/sweep through the local process pool and through a real single-node Slurm (slurm-wlm +
# munge started here, stopped on exit), then scripts/plot on the result.
# usage: test_sweep.sh path/to/acerac
set -u
bin=$(readlink -f "${1:?usage: test_sweep.sh path/to/acerac}")
root=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }
algos=random
"$bin" train --algo sac --env Pendulum --help > /dev/null 2>&1 && algos=random,sac
grid=(--algos $algos --envs Pendulum --seeds 0-1 --bin "$bin")
train=(-- --steps 400 --eval-every 200 --eval-episodes 1)
want_runs=$(( $(echo $algos | tr ',' '\n' | wc -l) * 2 ))

check_sweep() {  # dir label
    local n=0
    for r in "$1"/Pendulum/*/seed*; do
        [ -f "$r/DONE" ] && [ "$(grep -c . "$r/results.csv")" -eq 4 ] && n=$((n + 1))
    done
    [ $n -eq $want_runs ] && pass "$2: $n runs complete" || fail "$2: $n of $want_runs runs complete"
}

# --- local pool
"$root/scripts/sweep" "${grid[@]}" --out "$tmp/local" -j 2 "${train[@]}" > "$tmp/local.out" 2>&1 \
    || fail "local sweep failed: $(tail -3 "$tmp/local.out")"
check_sweep "$tmp/local" "local sweep"
# As many processes as cores: each run's update gets one thread (no oversubscription).
cores=$(nproc)
want_threads=$(( cores / 2 > 0 ? cores / 2 : 1 ))
grep -q "update-threads = $want_threads" "$tmp/local/Pendulum/random/seed0/config.ini" \
    && pass "runs get cores / jobs = $want_threads update thread(s)" \
    || fail "update-threads not $want_threads: $(grep update-threads "$tmp/local/Pendulum/random/seed0/config.ini")"
# Seeds differ, the same seed reproduces.
a=$(cut -d, -f2 "$tmp/local/Pendulum/random/seed0/results.csv" | tail -1)
b=$(cut -d, -f2 "$tmp/local/Pendulum/random/seed1/results.csv" | tail -1)
[ "$a" != "$b" ] && pass "seeds give different runs" || fail "seed0 and seed1 identical"
# A second call skips finished runs and resumes an unfinished one.
rm "$tmp/local/Pendulum/random/seed1/DONE"
"$root/scripts/sweep" "${grid[@]}" --out "$tmp/local" -j 2 "${train[@]}" > "$tmp/local2.out" 2>&1
grep -q "skip (done)" "$tmp/local/logs/Pendulum_random_seed0.log" && pass "finished runs skipped" || fail "no skip"
grep -q "run already complete\|resumed\|eval @ 400" "$tmp/local/logs/Pendulum_random_seed1.log" \
    && [ -f "$tmp/local/Pendulum/random/seed1/DONE" ] && pass "unfinished run continued" || fail "unfinished run not continued"
"$root/scripts/sweep" --algos random --envs Pendulum --seeds x --out "$tmp/bad" --bin "$bin" > /dev/null 2> "$tmp/err"
[ $? -ne 0 ] && grep -q "bad seed 'x'" "$tmp/err" && pass "bad seed list rejected" || fail "bad seeds: $(cat "$tmp/err")"
# A space-separated list leaves a stray word before --: refused by name, nothing started.
"$root/scripts/sweep" --algos random --envs Pendulum --seeds 0 1 --out "$tmp/stray" --bin "$bin" \
    -- --steps 400 > /dev/null 2> "$tmp/err"
[ $? -eq 2 ] && grep -q "unexpected argument '1'" "$tmp/err" && [ ! -e "$tmp/stray" ] \
    && pass "stray argument before -- named: $(cat "$tmp/err")" || fail "stray argument: $(cat "$tmp/err")"
"$root/scripts/sweep" --algos random --envs Pendulum --seeds 0 --out "$tmp/stray" --bin "$bin" \
    --steps 400 > /dev/null 2> "$tmp/err"
[ $? -eq 2 ] && grep -q "unknown option '--steps' (options for every acerac train go after --)" "$tmp/err" \
    && [ ! -e "$tmp/stray" ] && pass "train option before -- named: $(cat "$tmp/err")" \
    || fail "train option before --: $(cat "$tmp/err")"

# An option of another algorithm: acerac's own message comes through, nothing started.
"$root/scripts/sweep" --algos sac --envs Pendulum --seeds 0 --out "$tmp/other" --bin "$bin" \
    -- --window-length 8 > /dev/null 2> "$tmp/err"
[ $? -ne 0 ] && grep -qF "error: --window-length is an option of acerac, not of sac (acerac train --algo sac --help lists sac's)" "$tmp/err" \
    && [ ! -e "$tmp/other/Pendulum" ] && pass "another algorithm's option named: $(cat "$tmp/err")" \
    || fail "another algorithm's option: $(cat "$tmp/err")"

touch "$tmp/a_file"
"$root/scripts/sweep" --algos random --envs Pendulum --seeds 0 --out "$tmp/a_file" --bin "$bin" \
    -- --steps 400 > /dev/null 2> "$tmp/err"
[ $? -eq 2 ] && [ "$(cat "$tmp/err")" = "sweep: --out: '$tmp/a_file' exists and is not a folder" ] \
    && pass "--out FILE refused in one line" || fail "--out FILE: $(cat "$tmp/err")"

# --- validation before anything starts: each bad algo, env or forwarded option stops the sweep
# with the run's own error (as `acerac train` prints it), exit 2, no folder, nothing submitted.
mkdir -p "$tmp/cwd" "$tmp/fakebin"
cat > "$tmp/fakebin/sbatch" <<FAKE
#!/bin/sh
touch "$tmp/sbatch_called"; echo 4242
FAKE
chmod +x "$tmp/fakebin/sbatch"
(cd "$tmp/cwd" && "$bin" train --algo random --env Pendulum --dry-run --run-dir "$tmp/dry" > /dev/null 2>&1) \
    && [ ! -e "$tmp/dry" ] && [ -z "$(ls -A "$tmp/cwd")" ] \
    && pass "train --dry-run succeeds and writes nothing" || fail "train --dry-run wrote files or failed"
refused() {  # label bad-value sweep-args... (the grid is Pendulum x random unless overridden)
    local label=$1 bad=$2; shift 2
    local own
    own=$(cd "$tmp/cwd" && "$bin" train --seed 0 "$@" --dry-run 2>&1 | grep . | tail -1)
    rm -f "$tmp/sbatch_called"
    (cd "$tmp/cwd" && PATH="$tmp/fakebin:$PATH" "$root/scripts/sweep" --seeds 0-1 --bin "$bin" \
        --out "$tmp/refused" $SWEEP_ARGS) > "$tmp/v.out" 2> "$tmp/v.err"
    local rc=$?
    if [ $rc -eq 2 ] && grep -qF -- "$own" "$tmp/v.err" && grep -qF -- "$bad" "$tmp/v.err" \
        && [ ! -e "$tmp/refused" ] && [ ! -e "$tmp/sbatch_called" ] && [ -z "$(ls -A "$tmp/cwd")" ]; then
        pass "$label refused before starting: $(cat "$tmp/v.err")"
    else
        fail "$label: exit $rc, stderr '$(cat "$tmp/v.err")', run's own error '$own', folder $(ls -d "$tmp/refused" 2> /dev/null), sbatch $(ls "$tmp/sbatch_called" 2> /dev/null)"
    fi
}
SWEEP_ARGS="--algos random,nope --envs Pendulum" refused "bad algo" nope --algo nope --env Pendulum
SWEEP_ARGS="--algos random --envs Pendulum,Nowhere" refused "bad env" Nowhere --algo random --env Nowhere
SWEEP_ARGS="--algos random --envs Pendulum -- --steps 400 --no-such-flag 3" \
    refused "unknown forwarded option" no-such-flag --algo random --env Pendulum --steps 400 --no-such-flag 3
SWEEP_ARGS="--algos random --envs Pendulum -- --eval-episodes 0" \
    refused "bad forwarded value" eval-episodes --algo random --env Pendulum --eval-episodes 0
SWEEP_ARGS="--algos random,nope --envs Pendulum --slurm" refused "bad algo with --slurm" nope --algo nope --env Pendulum
# The fake sbatch is reached when the grid is valid (so the check above can fail).
rm -f "$tmp/sbatch_called"
PATH="$tmp/fakebin:$PATH" "$root/scripts/sweep" --algos random --envs Pendulum --seeds 0 --bin "$bin" \
    --out "$tmp/fake_slurm" --slurm > "$tmp/fs.out" 2>&1
[ -e "$tmp/sbatch_called" ] && grep -q "array 4242" "$tmp/fs.out" && pass "a valid grid reaches sbatch" \
    || fail "valid grid did not reach the fake sbatch: $(cat "$tmp/fs.out")"

# --- plot
if /usr/bin/python3 -c "import matplotlib" 2> /dev/null; then
    "$root/scripts/plot" "$tmp/local" > "$tmp/plot.out" 2>&1 || fail "plot failed: $(tail -3 "$tmp/plot.out")"
    [ -s "$tmp/local/learning_curves.png" ] && head -c 8 "$tmp/local/learning_curves.png" | grep -q PNG \
        && pass "plot wrote learning_curves.png" || fail "no learning_curves.png"
    [ -s "$tmp/local/smoothness.png" ] && pass "plot wrote smoothness.png" || fail "no smoothness.png"
    grep -q "^Pendulum *random *2" "$tmp/plot.out" && grep -q "IQM" "$tmp/plot.out" \
        && pass "plot printed the final-return table" || fail "plot table: $(cat "$tmp/plot.out")"
else
    echo "skip: python3-matplotlib missing (scripts/setup installs it)"
fi

# --- Slurm (a real single-node cluster; recipe in the project's notes)
cleanup() {
    if [ -n "${SLURM_CONF:-}" ]; then scontrol shutdown > /dev/null 2>&1; fi
    for p in ${CPID:-} ${DPID:-}; do
        for _ in $(seq 1 50); do kill -0 $p 2> /dev/null || break; sleep 0.1; done
        kill -9 $p 2> /dev/null
    done
    if [ -n "${MPID:-}" ]; then kill $MPID 2> /dev/null; fi
    rm -rf "$tmp"
}
trap cleanup EXIT
if command -v slurmctld > /dev/null && command -v munged > /dev/null && [ "$(id -u)" -eq 0 ]; then
    s=$tmp/slurm; mkdir -p $s/state $s/spool $s/log
    install -d -o munge -g munge -m 0755 /run/munge
    [ -f /etc/munge/munge.key ] || runuser -u munge -- mungekey --create > /dev/null
    if [ ! -S /run/munge/munge.socket.2 ] || ! munge -n > /dev/null 2>&1; then
        runuser -u munge -- /usr/sbin/munged && MPID=$(cat /run/munge/munged.pid)
    fi
    cat > $s/slurm.conf <<CONF
ClusterName=ci
SlurmctldHost=localhost
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerParameters=batch_sched_delay=0
ReturnToService=2
MailProg=/bin/true
StateSaveLocation=$s/state
SlurmdSpoolDir=$s/spool
SlurmctldPidFile=$s/slurmctld.pid
SlurmdPidFile=$s/slurmd.pid
SlurmctldLogFile=$s/log/slurmctld.log
SlurmdLogFile=$s/log/slurmd.log
NodeName=localhost CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
    export SLURM_CONF=$s/slurm.conf
    slurmctld -D > $s/ctld.err 2>&1 & CPID=$!
    slurmd -D > $s/slurmd.err 2>&1 & DPID=$!
    for _ in $(seq 1 100); do [ "$(sinfo -h -o %T 2> /dev/null)" = idle ] && break; sleep 0.2; done
    if [ "$(sinfo -h -o %T 2> /dev/null)" = idle ]; then
        pass "single-node Slurm is up"
        timeout 300 "$root/scripts/sweep" "${grid[@]}" --out "$tmp/slurm_sweep" --slurm --wait \
            "${train[@]}" > "$tmp/slurm.out" 2>&1 || fail "slurm sweep failed: $(tail -3 "$tmp/slurm.out")"
        grep -q "submitted Slurm array" "$tmp/slurm.out" && pass "sweep submitted a job array" || fail "no array: $(cat "$tmp/slurm.out")"
        job=$(grep -o "array [0-9]*" "$tmp/slurm.out" | awk '{print $2}')
        ok=$(scontrol show job "$job" 2> /dev/null | grep -c "JobState=COMPLETED")
        [ "$ok" -eq $want_runs ] && pass "all $ok array tasks COMPLETED" || fail "$ok of $want_runs tasks completed"
        check_sweep "$tmp/slurm_sweep" "slurm sweep"
        # Same run folders and numbers as the local pool.
        for r in "$tmp"/local/Pendulum/*/seed0; do
            rel=${r#$tmp/local/}
            cut -d, -f1-4 "$r/results.csv" | cmp -s - <(cut -d, -f1-4 "$tmp/slurm_sweep/$rel/results.csv") \
                || fail "slurm and local differ for $rel"
        done
        pass "slurm runs equal the local ones"
    else
        fail "Slurm did not come up: $(tail -3 $s/ctld.err $s/slurmd.err)"
    fi
else
    echo "skip: Slurm test needs root and slurm-wlm + munge (scripts/setup installs them)"
fi

echo "$fails failure(s)"
[ $fails -eq 0 ]
