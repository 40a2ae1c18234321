#!/usr/bin/env bash
# Bytes written over a run stay within a small constant of the bytes kept: results.csv and
# progress.csv are appended, not rewritten (docs/training.md#files-of-a-run). A 200k-step random
# run logging every 10 steps (20,000 progress rows) must write at most 3x its folder's size; the
# count is the kernel's wchar of the finished process (all its write() bytes, also to /dev/null).
# usage: test_write_volume.sh path/to/acerac
set -u
bin=$(readlink -f "${1:?usage: test_write_volume.sh path/to/acerac}")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# wchar of this shell includes that of its waited-for children.
written=$(bash -c '"$0" train --algo random --env Pendulum --steps 200000 --log-every 10 \
    --run-dir "$1" > /dev/null 2>&1 || exit 1; grep "^wchar" /proc/$$/io | tr -dc 0-9' "$bin" "$tmp/run") \
    || { echo "FAIL: the run failed"; exit 1; }
kept=$(du -cb "$tmp"/run/* | tail -1 | cut -f1)
rows=$(grep -c . "$tmp/run/progress.csv")
ratio=$(awk -v w="$written" -v k="$kept" 'BEGIN { printf "%.2f", w / k }')
echo "written $written bytes, kept $kept bytes ($rows progress lines): ratio $ratio"
[ "$rows" -eq 20001 ] || { echo "FAIL: $rows progress lines, want 20001"; exit 1; }
awk -v r="$ratio" 'BEGIN { exit !(r <= 3) }' || { echo "FAIL: ratio $ratio > 3"; exit 1; }
echo "ok"
