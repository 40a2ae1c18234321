#!/usr/bin/env bash
# --noise on every algorithm (docs/noise.md): each trains a few hundred Pendulum steps with every
# process it accepts (updates and a checkpoint included), refuses the others with
# one line and exit 2, and lists the noise flags in its --help.
# usage: test_noise_cli.sh path/to/acerac
set -u
bin=${1:?usage: test_noise_cli.sh path/to/acerac}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }

processes="white ar1 ou pink colored gsde"
# What each algorithm accepts (docs/noise.md#how-each-algorithm-uses-the-noise).
accepts() {
    case $1 in
        sac | ppo) echo "white ar1 ou pink colored gsde" ;;
        td3) echo "white ar1 ou pink colored" ;;
        acerac) echo "white ar1 ou" ;;
        acer) echo "white" ;;
        *) echo "?" ;;
    esac
}
# Small, fast settings that still run updates within 300 steps.
small() {
    case $1 in
        ppo) echo "--horizon 100 --batch-size 50 --epochs 2 --hidden 32,32" ;;
        *) echo "--learning-starts 100 --batch-size 16 --hidden 32,32" ;;
    esac
}

for algo in $("$bin" algos --names); do
    [ "$algo" = random ] && continue
    ok=$(accepts "$algo")
    if [ "$ok" = "?" ]; then fail "$algo: no --noise expectations in this test"; continue; fi
    "$bin" train --algo "$algo" --env Pendulum --help > "$tmp/help" 2>&1
    for flag in --noise --noise-alpha --noise-theta --noise-beta --noise-reset --noise-chunk; do
        grep -q -- "$flag " "$tmp/help" || fail "$algo --help lacks $flag"
    done
    for p in $processes; do
        run="$tmp/$algo-$p"
        if [[ " $ok " == *" $p "* ]]; then
            # shellcheck disable=SC2046
            if "$bin" train --algo "$algo" --env Pendulum --noise "$p" --steps 300 --eval-every 300 \
                --eval-episodes 1 --checkpoint-every 200 --log-every 100 --seed 1 $(small "$algo") \
                --run-dir "$run" > /dev/null 2> "$run.err" \
                && [ -f "$run/DONE" ] && [ "$(grep -c . "$run/results.csv")" -eq 3 ] \
                && grep -q "^noise = \"\\?$p\"\\?$" "$run/config.ini"; then
                awk -F, 'NR>1 && ($2 != $2+0 || $2 < -2000 || $2 > 0) {exit 1}' "$run/results.csv" \
                    && pass "$algo trains with --noise $p" \
                    || fail "$algo --noise $p: implausible results $(cat "$run/results.csv")"
            else
                fail "$algo --noise $p: $(tail -3 "$run.err")"
            fi
        else
            "$bin" train --algo "$algo" --env Pendulum --noise "$p" --steps 300 \
                --run-dir "$run" > /dev/null 2> "$run.err"
            rc=$?
            if [ $rc -eq 2 ] && [ "$(grep -c . "$run.err")" -eq 1 ] \
                && grep -q -- "--noise \(must\|cannot\) be" "$run.err" && [ ! -e "$run" ]; then
                pass "$algo refuses --noise $p: $(cat "$run.err")"
            else
                fail "$algo --noise $p: exit $rc, want 2 and one line: $(cat "$run.err")"
            fi
        fi
    done
done

# Bad values: one line naming the flag, exit 2.
expect_error() {
    local what=$1 needle=$2; shift 2
    "$bin" "$@" > "$tmp/out" 2> "$tmp/err"; local rc=$?
    if [ $rc -eq 2 ] && grep -qF -- "$needle" "$tmp/err" && [ "$(grep -c . "$tmp/err")" -eq 1 ]; then
        pass "$what"
    else fail "$what: exit $rc: $(cat "$tmp/err")"; fi
}
expect_error "unknown process" "--noise must be white, ar1, ou, pink, colored or gsde (got 'brown')" \
    train --algo sac --env Pendulum --noise brown --run-dir "$tmp/e1"
expect_error "rollout of a fixed policy refuses gsde" "--noise cannot be gsde for a fixed policy" \
    rollout --env Pendulum --policy zero --noise gsde --episodes 1 --out "$tmp/g.csv"
# rollout --policy RUN_DIR --noise gsde: a gSDE run's own exploration, smoother than white noise of
# the same scale (the exploration rms the rollout reports) around the same deterministic policy.
"$bin" train --algo sac --env Pendulum --noise gsde --sde-sample-freq 8 --steps 1200 \
    --learning-starts 1000 --eval-every 1200 --eval-episodes 1 --hidden 32,32 --seed 0 \
    --run-dir "$tmp/gsderun" > /dev/null 2>&1 || fail "train --noise gsde for the rollout"
"$bin" rollout --policy "$tmp/gsderun" --noise gsde --episodes 3 --seed 3 --out "$tmp/gx.csv" \
    2> "$tmp/gx.err" || fail "rollout --policy RUN --noise gsde: $(cat "$tmp/gx.err")"
rms=$(grep -o "exploration rms [0-9.e+-]*" "$tmp/gx.err" | awk '{print $3}')
"$bin" rollout --policy "$tmp/gsderun" --noise white --noise-std "${rms:-0.1}" --episodes 3 \
    --seed 3 --out "$tmp/wx.csv" 2> /dev/null || fail "rollout --policy RUN --noise white"
hf() { awk -F, 'NR > 1 {s += $6; n++} END {if (n) printf "%.4f", s / n}' "$1"; }
g=$(hf "$tmp/gx.csv"); w=$(hf "$tmp/wx.csv")
if [ "$(grep -c . "$tmp/gx.csv")" -eq 4 ] && [ -n "$rms" ] \
    && awk -v g="$g" -v w="$w" 'BEGIN {exit !(g < 0.5 * w)}'; then
    pass "rollout of a gSDE run: hf power $g against $w for white noise of its rms $rms"
else
    fail "rollout of a gSDE run: hf power $g vs white $w (rms '$rms'): $(cat "$tmp/gx.err")"
fi
expect_error "rollout --noise gsde with --noise-std" "do not apply" \
    rollout --policy "$tmp/gsderun" --noise gsde --noise-std 0.2 --episodes 1
expect_error "ou theta 0" "--noise-theta" train --algo sac --env Pendulum --noise ou --noise-theta 0 --run-dir "$tmp/e2"
expect_error "pink with beta 2" "--noise-beta" train --algo ppo --env Pendulum --noise pink --noise-beta 2 --run-dir "$tmp/e3"
expect_error "bad reset rule" "--noise-reset" train --algo acerac --env Pendulum --noise-reset sometimes --run-dir "$tmp/e4"
# ACERAC's old name alpha still means noise_alpha.
printf 'alpha = 0.7\n' > "$tmp/old.ini"
"$bin" train --algo acerac --env Pendulum --config "$tmp/old.ini" --steps 0 --eval-episodes 1 \
    --run-dir "$tmp/old" > /dev/null 2> "$tmp/old.err"
grep -q "^noise-alpha = 0.7$" "$tmp/old/config.ini" && grep -q "key 'alpha' is deprecated" "$tmp/old.err" \
    && pass "acerac: old key alpha sets noise-alpha" || fail "acerac alpha: $(cat "$tmp/old.err")"

# rollout --noise: the zero policy plus each process, seen through rollout's smoothness columns.
# With sigma 0.3 the mean squared difference of consecutive actions is 2 sigma^2 (1 - alpha):
# 0.18 for white, 0.09 for ar1 with alpha 0.5 (40 Pendulum episodes of 200 steps, within 10 %:
# about 4 standard errors);
# pink is smoother still and has the lowest mean frequency.
msd_of() { awk -F, 'NR > 1 {s += $5; n++} END {printf "%.4f", s / n}' "$1"; }
freq_of() { awk -F, 'NR > 1 {s += $7; n++} END {printf "%.3f", s / n}' "$1"; }
for p in white ar1 ou pink; do
    "$bin" rollout --env Pendulum --policy zero --episodes 40 --noise $p --noise-std 0.3 \
        --out "$tmp/roll_$p.csv" 2> "$tmp/roll.err" || fail "rollout --noise $p: $(cat "$tmp/roll.err")"
done
head -1 "$tmp/roll_white.csv" | grep -q "action_msd,action_hf_power,action_mean_freq_hz" \
    && pass "rollout CSV has the smoothness columns" || fail "rollout header: $(head -1 "$tmp/roll_white.csv")"
awk -v w="$(msd_of "$tmp/roll_white.csv")" -v a="$(msd_of "$tmp/roll_ar1.csv")" \
    -v p="$(msd_of "$tmp/roll_pink.csv")" 'BEGIN {exit !(w > 0.162 && w < 0.198 && a > 0.081 && a < 0.099 && p < a)}' \
    && pass "rollout --noise msd: white $(msd_of "$tmp/roll_white.csv") (0.18), ar1 $(msd_of "$tmp/roll_ar1.csv") (0.09), pink $(msd_of "$tmp/roll_pink.csv")" \
    || fail "rollout --noise msd: white $(msd_of "$tmp/roll_white.csv"), ar1 $(msd_of "$tmp/roll_ar1.csv"), pink $(msd_of "$tmp/roll_pink.csv")"
awk -v w="$(freq_of "$tmp/roll_white.csv")" -v p="$(freq_of "$tmp/roll_pink.csv")" 'BEGIN {exit !(p < w)}' \
    && pass "pink's mean frequency $(freq_of "$tmp/roll_pink.csv") Hz < white's $(freq_of "$tmp/roll_white.csv") Hz" \
    || fail "mean frequency: pink $(freq_of "$tmp/roll_pink.csv"), white $(freq_of "$tmp/roll_white.csv")"
# --time-scale 3 gives the process train would explore with: alpha 0.5 -> 0.5^(1/3), so the msd
# is 2 sigma^2 (1 - 0.794) = 0.037; an explicit --noise-alpha is kept (0.09). HalfCheetah (Pendulum
# has no time scale): 2 episodes of 3000 steps, 6 action dimensions.
"$bin" rollout --env HalfCheetah --policy zero --episodes 2 --time-scale 3 --noise ar1 \
    --noise-std 0.3 --out "$tmp/roll_k3.csv" 2> "$tmp/roll.err" || fail "rollout K 3: $(cat "$tmp/roll.err")"
"$bin" rollout --env HalfCheetah --policy zero --episodes 2 --time-scale 3 --noise ar1 \
    --noise-alpha 0.5 --noise-std 0.3 --out "$tmp/roll_k3_kept.csv" 2> "$tmp/roll.err" \
    || fail "rollout K 3 alpha: $(cat "$tmp/roll.err")"
awk -v r="$(msd_of "$tmp/roll_k3.csv")" -v k="$(msd_of "$tmp/roll_k3_kept.csv")" \
    'BEGIN {exit !(r > 0.0334 && r < 0.0408 && k > 0.081 && k < 0.099)}' \
    && pass "rollout --time-scale 3 --noise ar1: msd $(msd_of "$tmp/roll_k3.csv") (0.037, alpha rescaled), explicit alpha $(msd_of "$tmp/roll_k3_kept.csv") (0.09)" \
    || fail "rollout --time-scale 3 msd: $(msd_of "$tmp/roll_k3.csv"), explicit alpha $(msd_of "$tmp/roll_k3_kept.csv")"
"$bin" rollout --env Pendulum --policy zero --episodes 2 --noise ar1 --seed 4 --out "$tmp/r1.csv" 2> /dev/null
"$bin" rollout --env Pendulum --policy zero --episodes 2 --noise ar1 --seed 4 --out "$tmp/r2.csv" 2> /dev/null
cmp -s "$tmp/r1.csv" "$tmp/r2.csv" && pass "rollout --noise: same seed, same episodes" || fail "rollout --noise not deterministic"
expect_error "rollout --noise-std without --noise" "--noise-std needs --noise" \
    rollout --env Pendulum --noise-std 0.2
expect_error "rollout unknown noise" "brown" rollout --env Pendulum --noise brown

echo "$fails failure(s)"
[ $fails -eq 0 ]
