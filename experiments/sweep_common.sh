# What the experiment scripts (evidence.sh, zoo.sh, noise.sh) share: their command line (--bin
# PATH, --jobs N, --collect) and the copying of finished runs into experiments/results. Source it
# after setting `root`; it defines `sweep` (scripts/sweep at low priority, one run per core, two
# runs at a time unless --jobs says otherwise), `bin_args` (--bin PATH when given, for scripts
# that call scripts/sweep through another script) and `collect_only`.
sweep=(nice -n 19 "$root/scripts/sweep" -j 2 --threads-per-run 1)
bin_args=()
collect_only=0

# parse_experiment_args SCRIPT_NAME ARGS...: --bin PATH (another acerac binary), --jobs N (runs at
# a time, one core each), --collect (only copy the finished runs); anything else is one line and
# exit 2.
parse_experiment_args() {
    local name=$1
    shift
    while [ $# -gt 0 ]; do
        case "$1" in
            --bin)
                [ $# -ge 2 ] || { echo "$name: --bin needs a path" >&2; exit 2; }
                bin_args=(--bin "$2")
                sweep+=("${bin_args[@]}")
                shift 2
                ;;
            -j | --jobs)
                [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]*$ ]] \
                    || { echo "$name: --jobs needs a positive integer, got '${2-}'" >&2; exit 2; }
                sweep+=(-j "$2")  # scripts/sweep takes the last -j given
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

# layout_reduced_scale_runs RESULTS OUT: ACERAC's committed 250k runs of
# RESULTS/reduced_scale/<critic>/<env>/acerac/seed<N> (the same arguments as evidence.sh's)
# placed as evidence.sh's sweep in OUT holds them (value critic -> defaults/, noise-value ->
# noise-value/), each marked as a committed run; a run OUT has finished already is kept.
layout_reduced_scale_runs() {
    local results=$1 out=$2 variant set_name from rel to
    for variant in value noise-value; do
        set_name=$([ "$variant" = value ] && echo defaults || echo noise-value)
        for from in "$results/reduced_scale/$variant"/*/acerac/seed*; do
            [ -f "$from/results.csv" ] || continue
            rel=${from#"$results/reduced_scale/$variant/"}
            to=$out/$set_name/$rel
            [ -f "$to/DONE" ] && continue
            mkdir -p "$to"
            cp "$from/config.ini" "$from/results.csv" "$to/"
            echo "committed run" > "$to/DONE"
        done
    done
}
