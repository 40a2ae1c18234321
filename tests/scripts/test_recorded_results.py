#!/usr/bin/python3
"""The recorded runs in experiments/results/ are data the README quotes, so they must stay
checkable: every run folder has a results.csv whose evaluations reach the steps of its config.ini,
that config.ini is accepted by `acerac train --config ... --dry-run` (it repeats the run), and
every row of the README's reduced-scale table equals the final evaluation of its run, with its
published 0.25M figure as in experiments/published/acerac_release.csv and the ratio of the two.
usage: test_recorded_results.py ACERAC_BINARY"""
import csv
import glob
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RESULTS = os.path.join(ROOT, "experiments", "results")
RELEASE = os.path.join(ROOT, "experiments", "published", "acerac_release.csv")
fails = 0


def check(ok, what):
    global fails
    print(("ok: " if ok else "FAIL: ") + what)
    fails += 0 if ok else 1


def config_steps(path):
    for line in open(path):
        m = re.match(r"\s*steps\s*=\s*(\d+)\s*$", line)
        if m:
            return int(m.group(1))
    return None


def final_evaluation(results_csv):
    rows = list(csv.DictReader(open(results_csv, newline="")))
    return int(float(rows[-1]["time_step"])), float(rows[-1]["eval_return_mean"]), rows


def check_run(binary, run):
    name = os.path.relpath(run, RESULTS)
    config = os.path.join(run, "config.ini")
    check(os.path.isfile(config), f"{name}: config.ini present")
    if not os.path.isfile(config):
        return
    step, _, rows = final_evaluation(os.path.join(run, "results.csv"))
    steps = [int(float(r["time_step"])) for r in rows]
    check(steps == sorted(set(steps)), f"{name}: evaluation steps strictly increase")
    check(step == config_steps(config), f"{name}: last evaluation at {step} = steps of config.ini")
    dry = subprocess.run([binary, "train", "--config", config, "--dry-run"],
                         capture_output=True, text=True)
    check(dry.returncode == 0, f"{name}: config.ini passes --dry-run ({dry.stderr.strip()[:200]})")


def published_at(env, budget):
    """(mean, spread) of the authors' later ACERAC at budget, from the published-results CSV."""
    for r in csv.DictReader(open(RELEASE, newline="")):
        if r["env"] == env and r["algo"] == "acerac" and int(r["budget_steps"]) == budget:
            return float(r["return_mean"]), float(r["return_spread"])
    return None


def readme_rows():
    """(env, variant folder, ours, (published mean, sd), ratio) of the reduced-scale table."""
    text = open(os.path.join(ROOT, "README.md")).read()
    section = text[text.index("### Reduced-scale reproduction"):]
    section = section[:section.index("\n## ")]
    rows = []
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 5 or not re.fullmatch(r"\d+", cells[2]):
            continue
        variant = "noise-value" if cells[1] == "noise-value" else "value"
        mean, sd = re.findall(r"(\d+) ± (\d+)", cells[3])[-1]
        rows.append((cells[0], variant, int(cells[2]), (float(mean), float(sd)),
                     float(cells[4].strip("()"))))
    return rows


def main():
    binary = sys.argv[1]
    runs = sorted(os.path.dirname(p) for p in
                  glob.glob(os.path.join(RESULTS, "**", "results.csv"), recursive=True))
    check(len(runs) >= 8, f"{len(runs)} recorded runs found (both variants on four envs)")
    for run in runs:
        check_run(binary, run)
    rows = readme_rows()
    check(len(rows) == 8, f"README reduced-scale table: {len(rows)} rows with a number")
    for env, variant, ours, published, ratio in rows:
        run = os.path.join(RESULTS, "reduced_scale", variant, env, "acerac", "seed0")
        _, final, _ = final_evaluation(os.path.join(run, "results.csv"))
        check(ours == round(final), f"README {env} {variant}: {ours} = final evaluation {final:.1f}")
        check(published == published_at(env, 250000),
              f"README {env} {variant}: published {published} = the CSV's 0.25M figure")
        check(abs(ratio - final / published[0]) < 0.0051,
              f"README {env} {variant}: ratio {ratio} = {final:.1f} / {published[0]:.0f}")
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
