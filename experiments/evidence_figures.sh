#!/usr/bin/env bash
# The evidence figures of the README, from the committed runs only: one figure per env (mean ± sd
# over the seeds that finished, published points with their spread) and all four side by side,
# drawn by scripts/plot --per-env --published into docs/images/evidence/. ACERAC's seed-0 runs
# live in experiments/results/reduced_scale/ (value → defaults, noise-value → noise-value); they
# are laid out beside the evidence runs as evidence.sh's sweep holds them.
#   experiments/evidence_figures.sh [OUT_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/docs/images/evidence}
runs=$(mktemp -d)
trap 'rm -rf "$runs"' EXIT
cp -r "$root/experiments/results/evidence/." "$runs/"
for variant in value noise-value; do
    set_name=$([ "$variant" = value ] && echo defaults || echo noise-value)
    for from in "$root/experiments/results/reduced_scale/$variant"/*/acerac/seed*; do
        [ -f "$from/results.csv" ] || continue
        rel=${from#"$root/experiments/results/reduced_scale/$variant/"}
        mkdir -p "$runs/$set_name/$rel"
        cp "$from/config.ini" "$from/results.csv" "$runs/$set_name/$rel/"
    done
done
mkdir -p "$out"
"$root/scripts/plot" "$runs" --per-env --published --out "$out" > /dev/null
rm -f "$out/smoothness.png"  # the README's evidence shows returns; smoothness is compare_noise's
ls "$out"/learning_curves*.png
