#!/usr/bin/python3
"""The recorded runs in experiments/results/ are data the README quotes, so they must stay
checkable: every run folder has a results.csv whose evaluations reach the steps of its config.ini,
that config.ini is accepted by `acerac train --config ... --dry-run` (it repeats the run), and
every row of the README's reduced-scale table equals the final evaluation of its run, with its
published 0.25M figure as in experiments/published/ and the ratio of the two.
usage: test_recorded_results.py ACERAC_BINARY"""
import glob
import importlib.util
import os
import re
import subprocess
import sys
from importlib.machinery import SourceFileLoader

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RESULTS = os.path.join(ROOT, "experiments", "results")
fails = 0


def load_plot_module():
    """scripts/plot as a module: its readers of results.csv, config.ini and the published CSVs."""
    loader = SourceFileLoader("acerac_plot", os.path.join(ROOT, "scripts", "plot"))
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader("acerac_plot", loader))
    loader.exec_module(module)
    return module


plot = load_plot_module()


def check(ok, what):
    global fails
    print(("ok: " if ok else "FAIL: ") + what)
    fails += 0 if ok else 1


def check_run(binary, run):
    name = os.path.relpath(run, RESULTS)
    config = os.path.join(run, "config.ini")
    check(os.path.isfile(config), f"{name}: config.ini present")
    if not os.path.isfile(config):
        return
    steps = [int(r["time_step"]) for r in plot.read_results(os.path.join(run, "results.csv"))]
    check(steps == sorted(set(steps)), f"{name}: evaluation steps strictly increase")
    check(str(steps[-1]) == plot.run_config(config).get("steps"),
          f"{name}: last evaluation at {steps[-1]} = steps of config.ini")
    dry = subprocess.run([binary, "train", "--config", config, "--dry-run"],
                         capture_output=True, text=True)
    check(dry.returncode == 0, f"{name}: config.ini passes --dry-run ({dry.stderr.strip()[:200]})")


def published_at(env, budget):
    """(mean, spread) of the authors' later ACERAC at budget, from experiments/published/."""
    for r in plot.load_published(os.path.join(ROOT, "experiments", "published")):
        if r["env"] == env and r["algo"] == "acerac" and r["budget_steps"] == budget:
            return r["return_mean"], r["return_spread"]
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
        final = plot.read_results(os.path.join(run, "results.csv"))[-1]["eval_return_mean"]
        check(ours == round(final), f"README {env} {variant}: {ours} = final evaluation {final:.1f}")
        check(published == published_at(env, 250000),
              f"README {env} {variant}: published {published} = the CSV's 0.25M figure")
        check(abs(ratio - final / published[0]) < 0.0051,
              f"README {env} {variant}: ratio {ratio} = {final:.1f} / {published[0]:.0f}")
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
