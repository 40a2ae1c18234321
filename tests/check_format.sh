#!/usr/bin/env bash
# Fails (and lists the files) when a C++ source is not clang-formatted with the repo's style.
set -u
cd "${1:?usage: check_format.sh SOURCE_DIR}"
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
    files=$(git ls-files --cached --others --exclude-standard -- '*.cpp' '*.h')
else
    files=$(find acerac envs baselines experiments tests -name '*.cpp' -o -name '*.h')
fi
bad=0
for f in $files; do
    [ -f "$f" ] || continue
    if ! clang-format --dry-run -Werror "$f" > /dev/null 2>&1; then
        echo "not clang-formatted: $f (run: clang-format -i $f)"
        bad=1
    fi
done
exit $bad
