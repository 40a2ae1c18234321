#!/usr/bin/python3
"""scripts/compare_noise --table-only on a fake comparison folder with known results.csv: each
(env, K, variant) row averages the last evaluation of its seeds, reports the shortest budget
reached, skips variants with no runs; --write puts the table into a file's marked block and
leaves the rest; --learning-starts reaches the off-policy runs only (a fake acerac binary
records its arguments); a bad variant, budget or --write file exits 2 with one line; and
docs/noise.md's recorded table is the one the committed runs (experiments/results/noise) give."""
import csv
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "compare_noise")
COLUMNS = ["time_step", "eval_return_mean", "eval_return_std", "eval_length_mean", "wall_time_s",
           "eval_action_msd", "eval_action_hf_power", "train_action_msd",
           "train_action_hf_power", "eval_action_mean_freq_hz", "train_action_mean_freq_hz"]
fails = 0
RECORDED_RUNS = 36  # experiments/noise.sh: 9 variants x Hopper, HalfCheetah x K = 1, 3


def check(ok, what):
    global fails
    print(("ok: " if ok else "FAIL: ") + what)
    fails += 0 if ok else 1


def write_run(folder, rows):
    """rows: (time_step, return, msd); the other columns derived so each is checkable."""
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for step, ret, msd in rows:
            w.writerow([step, ret, 1, 1000, 1, msd, 0.5, 2 * msd, 0.7, 3.0, 4.0])


with tempfile.TemporaryDirectory() as out:
    write_run(f"{out}/sac_white/Hopper/sac/seed0", [(0, -5, 0.9), (1000, 100, 0.2)])
    write_run(f"{out}/sac_white/Hopper/sac/seed1", [(0, -5, 0.9), (800, 300, 0.4)])
    write_run(f"{out}/td3_pink/Hopper/td3_ts3/seed0", [(0, 1, 0.1), (3000, 50, 0.05)])
    res = subprocess.run([SCRIPT, "--table-only", "--out", out, "--envs", "Hopper",
                          "--time-scales", "1,3"], capture_output=True, text=True)
    check(res.returncode == 0, f"--table-only exits 0 ({res.stderr.strip()})")
    rows = {}
    for line in res.stdout.splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[(cells[0], cells[1], cells[2])] = cells
    sac = rows.get(("Hopper", "1", "sac_white"))
    check(sac is not None and sac[3] == "2" and sac[4] == "800",
          f"sac_white row: 2 seeds, budget 800 (the shortest): {sac}")
    check(sac is not None and float(sac[5]) == 200 and abs(float(sac[6]) - 0.3) < 1e-9
          and abs(float(sac[9]) - 0.6) < 1e-9,
          f"sac_white: mean final return 200, eval msd 0.3, train msd 0.6: {sac}")
    td3 = rows.get(("Hopper", "3", "td3_pink"))
    check(td3 is not None and float(td3[5]) == 50 and td3[4] == "3000", f"td3_pink at K 3: {td3}")
    check(len(rows) == 2, f"variants without runs are left out: {sorted(rows)}")
    for args, needle in [(["--variants", "sac_brown"], "sac_brown"), (["--steps", "0"], "--steps"),
                         (["--steps", "30000", "--evals", "7"], "--evals")]:
        res = subprocess.run([SCRIPT, "--out", out] + args, capture_output=True, text=True)
        lines = [l for l in res.stderr.splitlines() if l.strip()]
        check(res.returncode == 2 and len(lines) == 1 and needle in lines[0],
              f"{' '.join(args)}: exit 2, one line naming {needle} ({res.stderr.strip()})")

    # --write: the block between the markers is the printed table, the text around it stays.
    doc = os.path.join(out, "doc.md")
    with open(doc, "w") as f:
        f.write("before\n<!-- noise comparison -->\nold\n<!-- end noise comparison -->\nafter\n")
    res = subprocess.run([SCRIPT, "--table-only", "--out", out, "--envs", "Hopper",
                          "--time-scales", "1,3", "--write", doc], capture_output=True, text=True)
    text = open(doc).read()
    check(res.returncode == 0 and text.startswith("before\n<!-- noise comparison -->\n")
          and text.endswith("\n<!-- end noise comparison -->\nafter\n") and "old" not in text
          and res.stdout.strip() in text, f"--write replaces the block only ({res.stderr.strip()})")
    with open(doc, "w") as f:
        f.write("no markers\n")
    res = subprocess.run([SCRIPT, "--table-only", "--out", out, "--write", doc],
                         capture_output=True, text=True)
    lines = [l for l in res.stderr.splitlines() if l.strip()]
    check(res.returncode == 2 and len(lines) == 1 and "noise comparison" in lines[0]
          and open(doc).read() == "no markers\n",
          f"--write to a file without the block: exit 2, one line, file unchanged ({lines})")

    # --learning-starts: given to SAC's runs, not to PPO's (which has no such option).
    fake = os.path.join(out, "fake_acerac")
    calls = os.path.join(out, "calls.txt")
    with open(fake, "w") as f:
        f.write(f"#!/bin/sh\necho \"$*\" >> {calls}\n")
    os.chmod(fake, 0o755)
    res = subprocess.run([SCRIPT, "--out", os.path.join(out, "fake"), "--variants",
                          "sac_white,ppo_white", "--envs", "Hopper", "--time-scales", "1",
                          "--steps", "30", "--evals", "3", "--learning-starts", "7", "-j", "1",
                          "--bin", fake], capture_output=True, text=True)
    seen = open(calls).read().splitlines() if os.path.exists(calls) else []
    sac = [c for c in seen if "--algo sac" in c]
    ppo = [c for c in seen if "--algo ppo" in c]
    check(res.returncode == 0 and sac and ppo and all("--learning-starts 7" in c for c in sac)
          and not any("--learning-starts" in c for c in ppo),
          f"--learning-starts reaches SAC only ({res.stderr.strip()[-200:]}; {seen})")
    res = subprocess.run([SCRIPT, "--out", out, "--learning-starts", "-1"], capture_output=True,
                         text=True)
    lines = [l for l in res.stderr.splitlines() if l.strip()]
    check(res.returncode == 2 and len(lines) == 1 and "--learning-starts" in lines[0],
          f"--learning-starts -1: exit 2, one line ({lines})")

# The recorded comparison: docs/noise.md's block is the committed runs' table, every run in it.
recorded = os.path.join(ROOT, "experiments", "results", "noise")
res = subprocess.run([SCRIPT, "--table-only", "--out", recorded], capture_output=True, text=True)
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import marked_block  # noqa: E402
block = marked_block.read_block(os.path.join(ROOT, "docs", "noise.md"), "noise comparison")
check(res.returncode == 0 and res.stdout.strip() == block.strip(),
      "docs/noise.md's table is experiments/results/noise's (experiments/noise.sh --collect "
      "rewrites it)")
rows = [l for l in block.splitlines()[2:] if l.startswith("| ")]
check(len(rows) == RECORDED_RUNS and all("| 1 | 30000 |" in l for l in rows),
      f"{len(rows)} of the recorded comparison's {RECORDED_RUNS} runs committed, each one seed "
      "at 30000 steps")

print(f"{fails} failure(s)")
sys.exit(1 if fails else 0)
