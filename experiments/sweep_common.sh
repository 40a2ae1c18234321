# What the experiment scripts (evidence.sh, zoo.sh) share: their command line (--bin PATH,
# --collect) and the copying of finished runs into experiments/results. Source it after setting
# `root`; it defines `sweep` (scripts/sweep at low priority, one run per core) and `collect_only`.
sweep=(nice -n 19 "$root/scripts/sweep" -j 2 --threads-per-run 1)
collect_only=0

# parse_experiment_args SCRIPT_NAME ARGS...: --bin PATH (another acerac binary), --collect (only
# copy the finished runs); anything else is one line and exit 2.
parse_experiment_args() {
    local name=$1
    shift
    while [ $# -gt 0 ]; do
        case "$1" in
            --bin)
                [ $# -ge 2 ] || { echo "$name: --bin needs a path" >&2; exit 2; }
                sweep+=(--bin "$2")
                shift 2
                ;;
            --collect) collect_only=1; shift ;;
            *) echo "$name: unknown argument '$1'" >&2; exit 2 ;;
        esac
    done
}

# collect_runs OUT RESULTS: every finished run under OUT (a DONE file) has its config.ini and
# results.csv copied to the same relative path under RESULTS (no checkpoints, no logs); runs
# marked "committed run" are in experiments/results already.
collect_runs() {
    local out=$1 results=$2 done_file run rel
    while IFS= read -r done_file; do
        grep -q "committed run" "$done_file" && continue
        run=$(dirname "$done_file")
        rel=${run#"$out"/}
        mkdir -p "$results/$rel"
        cp "$run/config.ini" "$run/results.csv" "$results/$rel/"
    done < <(find "$out" -name DONE 2> /dev/null | sort)
}

# adopt_committed_runs RESULTS OUT: every run committed under RESULTS counts as a finished run of
# the sweep in OUT (its config.ini and results.csv copied, a DONE file saying "committed run"),
# so a sweep started on a fresh machine runs only what is not committed yet.
adopt_committed_runs() {
    local results=$1 out=$2 csv run rel
    while IFS= read -r csv; do
        run=$(dirname "$csv")
        rel=${run#"$results"/}
        [ -f "$out/$rel/DONE" ] && continue
        mkdir -p "$out/$rel"
        cp "$run/config.ini" "$run/results.csv" "$out/$rel/"
        echo "committed run" > "$out/$rel/DONE"
    done < <(find "$results" -name results.csv 2> /dev/null | sort)
}
