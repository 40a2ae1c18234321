#!/usr/bin/env bash
# The benchmarks take bad arguments as the program does: one line naming the value, exit 2, no
# crash; and a tiny env_bench run prints its table.
set -uo pipefail
env_bench=$1 update_bench=$2
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }
refused() {  # description needle command...
    local what=$1 needle=$2
    shift 2
    local err
    err=$("$@" 2>&1 >/dev/null)
    local code=$?
    [ $code -eq 2 ] && grep -qF -- "$needle" <<< "$err" && ! grep -q "terminate\|what()" <<< "$err" \
        && pass "$what" || fail "$what: exit $code, stderr: $err"
}
refused "env_bench --help" "usage: env_bench" "$env_bench" --help
refused "env_bench steps not an integer" "'5x' is not an integer" "$env_bench" 5x
refused "env_bench zero envs" "usage: env_bench" "$env_bench" 100 0
refused "env_bench unknown env" "Pendulumm" "$env_bench" 100 2 Pendulumm
refused "update_bench iterations not an integer" "'abc' is not an integer" "$update_bench" abc
refused "update_bench zero iterations" "usage: update_bench" "$update_bench" 0
out=$("$env_bench" 200 2 pendulum 2>&1)
[ $? -eq 0 ] && grep -q "^Pendulum " <<< "$out" && pass "env_bench 200 2 pendulum prints its row" \
    || fail "env_bench tiny run: $out"
echo "$failures failure(s)"
[ $failures -eq 0 ]
