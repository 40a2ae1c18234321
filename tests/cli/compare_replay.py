#!/usr/bin/env python3
"""Compares `acerac replay` output with a PyBullet recording: observations, rewards, done flags.
usage: compare_replay.py REPLAY.csv RECORDING.csv OBS_TOL"""
import csv
import sys

ours = list(csv.DictReader(open(sys.argv[1])))
ref = list(csv.DictReader(open(sys.argv[2])))
tol = float(sys.argv[3])
if len(ours) != len(ref) + 1:  # our row 0 is the reset observation
    sys.exit(f"replay has {len(ours) - 1} steps, recording {len(ref)}")
worst = 0.0
for mine, theirs in zip(ours[1:], ref):
    for key in theirs:
        if key.startswith("obs_"):
            worst = max(worst, abs(float(mine[key]) - float(theirs[key])))
    if abs(float(mine["reward"]) - float(theirs["reward"])) > 1e-6:
        sys.exit(f"step {theirs['step']}: reward {mine['reward']} vs {theirs['reward']}")
    if int(mine["terminated"]) != int(theirs["done"]):
        sys.exit(f"step {theirs['step']}: terminated {mine['terminated']} vs done {theirs['done']}")
if worst > tol:
    sys.exit(f"max observation difference {worst:g} > {tol:g}")
print(f"{len(ref)} steps, max observation difference {worst:g}")
