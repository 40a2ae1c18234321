#!/usr/bin/env bash
# The seeded [fuzz] cases of test_robust under several mutation seeds (ACERAC_FUZZ_SEED), two at
# a time, e.g. before landing a change to a reader (docs/checkpoints.md#checks). Not a ctest: CI
# runs seed 0 only.
# usage: tests/robust/fuzz_seeds.sh BUILD_DIR [FIRST_SEED] [COUNT]   (e.g. build/asan 1 10)
set -u
build=${1:?usage: fuzz_seeds.sh BUILD_DIR [FIRST_SEED] [COUNT]}
first=${2:-1}
count=${3:-10}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
log=$(mktemp -d)
fails=0
run() {
    if ACERAC_FUZZ_SEED=$1 "$build/tests/robust/test_robust" "[fuzz]" > "$log/seed$1.log" 2>&1; then
        echo "seed $1: ok ($(grep -ho '[a-z]*: [0-9]* inputs' "$log/seed$1.log" | paste -sd, -))"
    else
        echo "seed $1: FAILED (log: $log/seed$1.log)"
        return 1
    fi
}
for ((s = first; s < first + count; s += 2)); do
    run $s & a=$!
    if ((s + 1 < first + count)); then run $((s + 1)) || fails=$((fails + 1)); fi
    wait $a || fails=$((fails + 1))
done
echo "$fails failed run(s); logs in $log"
[ $fails -eq 0 ]
