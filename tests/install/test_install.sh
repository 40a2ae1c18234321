#!/usr/bin/env bash
# Installed like a library: `cmake --install` into a fresh prefix, then a researcher's own project
# (tests/install/toy_plugin) builds an algorithm against it with find_package(acerac), and the
# installed `acerac` trains it. Also checks the installed program finds its shipped data (robot
# models, per-env configs) under <prefix>/share/acerac, not in the source tree.
# usage: test_install.sh BUILD_DIR SOURCE_DIR
set -u
build=${1:?usage: test_install.sh BUILD_DIR SOURCE_DIR}
src=${2:?usage: test_install.sh BUILD_DIR SOURCE_DIR}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }
prefix=$tmp/prefix

cmake --install "$build" --prefix "$prefix" > "$tmp/install.log" 2>&1 \
    || { cat "$tmp/install.log"; echo "FAIL: cmake --install"; exit 1; }
acerac=$prefix/bin/acerac
[ -x "$acerac" ] && pass "bin/acerac installed" || { echo "FAIL: no $acerac"; exit 1; }
[ -f "$prefix/include/acerac/core/agent/off_policy.h" ] && pass "headers installed" || fail "no headers"
grep -q '#include "acerac/core/agent/off_policy.h"' "$prefix/include/acerac/core/off_policy.h" \
    && pass "old header paths forward to the rooms" || fail "no forwarding header core/off_policy.h"
[ -f "$prefix/share/acerac/examples/toy_plugin/toy_agent.cpp" ] && pass "example plugin installed" \
    || fail "no share/acerac/examples/toy_plugin"
ls "$prefix"/lib*/cmake/acerac/aceracConfig.cmake > /dev/null 2>&1 && pass "package config" \
    || fail "no aceracConfig.cmake"

# The installed program runs from anywhere, with its own data.
(cd "$tmp" && "$acerac" envs > envs.txt) && grep -q '^Hopper' "$tmp/envs.txt" \
    && pass "installed acerac envs" || fail "installed acerac envs: $(cat "$tmp/envs.txt")"
(cd "$tmp" && "$acerac" rollout --env Hopper --policy zero --episodes 1 \
    --out "$tmp/hop.csv" > /dev/null 2>&1) && pass "installed rollout on Hopper (robot files)" \
    || fail "installed rollout on Hopper"
cp -r "$prefix/share/acerac" "$tmp/share-backup"
rm -rf "$prefix/share/acerac/robots"
mkdir -p "$prefix/share/acerac/robots"  # empty: the program must read robots from here
(cd "$tmp" && "$acerac" rollout --env Hopper --policy zero --episodes 1 --out "$tmp/x.csv" \
    > /dev/null 2> "$tmp/err")
grep -q "share/acerac/robots" "$tmp/err" && pass "installed program reads share/acerac/robots" \
    || fail "installed program does not read its own robots dir: $(cat "$tmp/err")"
rm -rf "$prefix/share/acerac" && cp -r "$tmp/share-backup" "$prefix/share/acerac"
"$acerac" train --algo sac --env Hopper --dry-run > "$tmp/dry" 2>&1 \
    && grep -q "share/acerac/configs/sac/Hopper.ini" "$tmp/dry" \
    && pass "installed train reads share/acerac/configs" || fail "config dir: $(cat "$tmp/dry")"

# A project of its own: find_package(acerac) + acerac_add_plugin().
build_toy() {  # build_toy SOURCE_DIR BUILD_DIR
    cmake -S "$1" -B "$2" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
        > "$2.log" 2>&1 && cmake --build "$2" >> "$2.log" 2>&1 \
        || { cat "$2.log"; echo "FAIL: the toy project in $1 does not build"; exit 1; }
    [ -f "$2/libacerac_toy.so" ] || { echo "FAIL: no $2/libacerac_toy.so"; exit 1; }
}
build_toy "$src/tests/install/toy_plugin" "$tmp/toy"
plugin=$tmp/toy/libacerac_toy.so
pass "toy plugin built"

# The same plugin written against the old flat header paths still builds, through the installed
# forwarding headers (each names the room its header moved to).
cp -r "$src/tests/install/toy_plugin" "$tmp/toy_old_src"
while IFS= read -r old; do
    rel=${old#"$prefix/include/"}
    new=$(sed -n 's/^#include "\(acerac\/core\/.*\)"$/\1/p' "$old")
    [ -n "$new" ] && sed -i "s|<$new>|<$rel>|" "$tmp/toy_old_src/toy_agent.cpp"
done < <(grep -l "^// Deprecated path" -r "$prefix/include/acerac/core")
grep -q "<acerac/core/agent.h>" "$tmp/toy_old_src/toy_agent.cpp" \
    && ! grep -q "<acerac/core/agent/" "$tmp/toy_old_src/toy_agent.cpp" \
    && pass "toy plugin rewritten to the old paths" \
    || fail "old paths: $(grep '#include <acerac' "$tmp/toy_old_src/toy_agent.cpp")"
build_toy "$tmp/toy_old_src" "$tmp/toy_old"
"$acerac" --plugin "$tmp/toy_old/libacerac_toy.so" algos --names 2>&1 | grep -qx toy \
    && pass "the toy plugin on the old header paths builds and loads" \
    || fail "old-path toy plugin does not load"

"$acerac" --plugin "$plugin" algos --names > "$tmp/names" 2>&1
grep -qx toy "$tmp/names" && grep -qx sac "$tmp/names" && pass "algos lists the plugin's toy" \
    || fail "algos --names: $(cat "$tmp/names")"
ACERAC_PLUGINS=$plugin "$acerac" algos --names | grep -qx toy && pass "\$ACERAC_PLUGINS" \
    || fail "ACERAC_PLUGINS not loaded"
"$acerac" train --plugin "$plugin" --algo toy --help > "$tmp/help" 2>&1
grep -q -- "--noise-std" "$tmp/help" && grep -q -- "--horizon" "$tmp/help" \
    && pass "train --algo toy --help lists its options" || fail "toy help: $(head -5 "$tmp/help")"

run=$tmp/run
"$acerac" train --plugin "$plugin" --algo toy --env Pendulum --steps 2000 --eval-every 1000 \
    --eval-episodes 2 --run-dir "$run" > "$tmp/train.log" 2>&1 \
    || fail "train --algo toy: $(tail -3 "$tmp/train.log")"
[ "$(grep -c . "$run/results.csv" 2>/dev/null)" -eq 4 ] && pass "toy trained: 3 evaluations" \
    || fail "toy results.csv: $(cat "$run/results.csv" 2>/dev/null)"
grep -q "^horizon = 400" "$run/config.ini" && pass "toy read its own configs/Pendulum.ini" \
    || fail "toy config: $(grep horizon "$run/config.ini")"
grep -q "loss/policy" "$run/progress.csv" && pass "toy updated (loss/policy in progress.csv)" \
    || fail "toy never updated: $(head -1 "$run/progress.csv")"

# The tools as subcommands of the installed program, from its own share/acerac (a copy of the
# prefix elsewhere: nothing may come from the source tree or this build).
moved=$tmp/moved_prefix
cp -a "$prefix" "$moved"
tools=$moved/share/acerac/scripts
for tool in plot sweep report compare-noise; do
    "$moved/bin/acerac" "$tool" --help > "$tmp/tool_help" 2>&1 && grep -qi "usage" "$tmp/tool_help" \
        && pass "installed acerac $tool --help" || fail "acerac $tool --help: $(head -3 "$tmp/tool_help")"
done
"$moved/bin/acerac" plot "$run" > "$tmp/plot.out" 2>&1 && [ -f "$run/learning_curves.png" ] \
    && pass "installed acerac plot draws the toy run" || fail "acerac plot: $(tail -3 "$tmp/plot.out")"
"$moved/bin/acerac" report "$run" --out "$tmp/report.html" > /dev/null 2>&1 \
    && grep -q "<html" "$tmp/report.html" && pass "installed acerac report" || fail "acerac report"
# The installed copy runs, told which program it came from and where the published data are.
mv "$tools/plot" "$tools/plot.real"
printf '#!/bin/sh\necho "installed plot $ACERAC_BIN $ACERAC_PUBLISHED_DIR $*"\n' > "$tools/plot"
chmod +x "$tools/plot"
"$moved/bin/acerac" plot a --b > "$tmp/stub.out" 2>&1
grep -qx "installed plot $moved/bin/acerac $moved/share/acerac/published a --b" "$tmp/stub.out" \
    && pass "acerac plot runs share/acerac/scripts/plot with the arguments as given" \
    || fail "acerac plot ran: $(cat "$tmp/stub.out")"
[ -f "$moved/share/acerac/published/rllib_baselines.csv" ] && pass "published results installed" \
    || fail "no share/acerac/published"
rm -f "$tools/plot"
"$moved/bin/acerac" plot "$run" > /dev/null 2> "$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "share/acerac/scripts/plot" "$tmp/err" \
    && pass "a missing installed tool: one line, exit 2" || fail "missing tool: exit $rc: $(cat "$tmp/err")"
grep -q "plot: acerac plot " "$run/train.log" && pass "train's hint names the installed acerac plot" \
    || fail "train's plot hint: $(grep 'plot:' "$run/train.log")"

# The docs' step-by-step block (docs/extending.md#out-of-tree-plugins) as written: install, copy
# the installed example, configure with CMAKE_PREFIX_PATH, build, train with evaluations. Only the
# prefix (~/acerac-install) and the build folder (build/release) are this test's own.
block=$(awk '/<!-- tests\/install\/test_install.sh runs the next code block -->/ {found = 1; next}
             found && /^```bash/ {inside = 1; next}
             inside && /^```/ {exit}
             inside {print}' "$src/docs/extending.md")
if [ -z "$block" ]; then
    fail "docs/extending.md has no tested out-of-tree block"
else
    block=${block//\~\/acerac-install/$tmp/doc_prefix}
    block=${block//build\/release/$build}
    mkdir -p "$tmp/doc_example"
    (cd "$tmp/doc_example" && bash -euo pipefail -c "$block") > "$tmp/doc_example.log" 2>&1 \
        && pass "the docs' out-of-tree example runs as written" \
        || fail "docs' out-of-tree example: $(tail -5 "$tmp/doc_example.log")"
    doc_results=$tmp/doc_example/my_algorithm/runs/toy/results.csv
    [ "$(grep -c . "$doc_results" 2>/dev/null)" -eq 12 ] \
        && pass "the docs' example evaluates 11 times (steps 0, 2000, ..., 20000)" \
        || fail "docs' example results.csv: $(cat "$doc_results" 2>/dev/null | head -3)"
fi

# Bad plugins: one line, exit 2.
"$acerac" --plugin "$tmp/nope.so" algos > /dev/null 2> "$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "nope.so" "$tmp/err" && [ "$(grep -c . "$tmp/err")" -eq 1 ] \
    && pass "missing plugin: exit 2" || fail "missing plugin: exit $rc: $(cat "$tmp/err")"
echo "not a library" > "$tmp/bad.so"
"$acerac" --plugin "$tmp/bad.so" algos > /dev/null 2> "$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "cannot be loaded" "$tmp/err" && pass "bad plugin: exit 2" \
    || fail "bad plugin: exit $rc: $(cat "$tmp/err")"

[ $fails -eq 0 ] && echo "all install checks passed" || { echo "$fails install checks failed"; exit 1; }
