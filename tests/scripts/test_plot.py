#!/usr/bin/python3
"""scripts/plot never draws a blank figure and reads any folder of runs: a run with one evaluation
is drawn as a marked point over a readable step range with a note (on the panel and on stdout);
smoothness panels with no value say why; loose run folders are grouped by the algo and env of
their config.ini, nested sweeps by their folder; it prints every results.csv it read and every
file it wrote; a folder with no evaluation is refused in one line."""
import os
import subprocess
import sys
import tempfile
from importlib.machinery import SourceFileLoader
from unittest import mock

from script_checks import ROOT, Checks

PLOT = os.path.join(ROOT, "scripts", "plot")
plot = SourceFileLoader("plot", PLOT).load_module()
HEADER = ("time_step,eval_return_mean,eval_return_std,eval_action_msd,eval_action_hf_power,"
          "eval_action_mean_freq_hz,train_action_msd,train_action_hf_power,"
          "train_action_mean_freq_hz\n")


def write_run(folder, algo, env, points, train_nan=False):
    """A run folder as `acerac train` leaves it: config.ini and results.csv."""
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "config.ini"), "w") as f:
        f.write(f'# resolved\nalgo = "{algo}"\nenv = "{env}"\ntime-scale = 1\n')
    train = "nan,nan,nan" if train_nan else "0.02,0.3,4.0"
    with open(os.path.join(folder, "results.csv"), "w") as f:
        f.write(HEADER)
        for step, ret in points:
            f.write(f"{step},{ret},1.0,0.01,0.2,3.0,{train}\n")


def run_plot(*args):
    p = subprocess.run([sys.executable, PLOT, *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


class Recorder:
    """The calls draw_curves / draw_smoothness make on their axes (the real ones still run)."""

    def __init__(self):
        self.calls = []

    def wrap(self, name):
        import matplotlib.axes
        original = getattr(matplotlib.axes.Axes, name)

        def call(ax, *args, **kwargs):
            self.calls.append((name, args, kwargs))
            return original(ax, *args, **kwargs)
        return mock.patch.object(matplotlib.axes.Axes, name, call)

    def named(self, name):
        return [(a, k) for n, a, k in self.calls if n == name]


def main():
    check = Checks()
    with tempfile.TemporaryDirectory() as tmp:
        # A young run: one evaluation, no training episode ended yet.
        young = os.path.join(tmp, "young")
        write_run(young, "sac", "Hopper", [(0, 16.3)], train_nan=True)
        runs = plot.load_runs(young)
        plot.pyplot()
        rec = Recorder()
        import matplotlib.figure
        saved = matplotlib.figure.Figure.savefig
        at_save = []

        def savefig(fig, *args, **kwargs):  # the step range as drawn
            at_save.extend(ax.get_xlim() for ax in fig.axes)
            return saved(fig, *args, **kwargs)
        with rec.wrap("plot"), rec.wrap("text"), \
                mock.patch.object(matplotlib.figure.Figure, "savefig", savefig):
            plot.draw_curves(runs, [], os.path.join(tmp, "c.png"))
        lines = rec.named("plot")
        check(len(lines) == 1 and lines[0][1].get("marker") == "o",
              f"every evaluation is marked: plot calls {[k for _, k in lines]}")
        check(len(at_save) == 1 and at_save[0][1] - at_save[0][0] >= 2000,
              f"one evaluation gets a readable step range, not ±0.04: {at_save}")
        notes = [a[2] for a, _ in rec.named("text")]
        check(any("1 evaluation" in n and "point" in n for n in notes),
              f"the panel notes the single evaluation: {notes}")
        rec = Recorder()
        with rec.wrap("text"):
            plot.draw_smoothness(runs, os.path.join(tmp, "s.png"))
        texts = [a[2] for a, _ in rec.named("text")]
        check(sum("no training episode has ended yet" in t for t in texts) == 3,
              f"the three behaviour panels say why they are empty: {texts}")
        rc, out, err = run_plot(young)
        check(rc == 0 and "note: Hopper sac has 1 evaluation so far" in out,
              f"one-evaluation note on stdout (exit {rc}): {out[-300:]} {err[-300:]}")
        wrote = [line.strip() for line in out.split("wrote:")[-1].splitlines() if line.strip()]
        check(sorted(os.path.basename(w) for w in wrote) ==
              ["learning_curves.png", "smoothness.png"] and all(os.path.isfile(w) for w in wrote),
              f"every file written is printed and exists: {wrote}")
        check(os.path.join(young, "results.csv") in out, "the results.csv read is printed")

        # Two runs with more evaluations: plain curves, no note.
        grown = plot.load_runs(young)
        write_run(young, "sac", "Hopper", [(0, 16.3), (1000, 40.0)])
        check(plot.few_evaluations(plot.load_runs(young), "Hopper") == "" and
              plot.few_evaluations(grown, "Hopper") != "", "the note is for one evaluation only")

        # Loose run folders, grouped by their config.ini; a nested sweep by its folder.
        loose = os.path.join(tmp, "loose")
        write_run(os.path.join(loose, "a"), "sac", "Hopper", [(0, 10), (100, 20)])
        write_run(os.path.join(loose, "b"), "sac", "Hopper", [(0, 30), (100, 40)])
        write_run(os.path.join(loose, "c"), "acerac", "Ant", [(0, 1), (100, 2)])
        write_run(os.path.join(loose, "rllib", "Ant", "ppo", "seed0"), "ppo", "Ant",
                  [(0, 5), (100, 6)])
        groups = {k: len(v) for k, v in plot.load_runs(loose).items()}
        check(groups == {("Hopper", "sac"): 2, ("Ant", "acerac"): 1, ("Ant", "rllib/ppo"): 1},
              f"loose runs grouped by config.ini, the nested sweep by its folder: {groups}")
        rc, out, _ = run_plot(loose)
        rows = [line.split() for line in out.splitlines() if line.startswith(("Hopper", "Ant"))]
        check(rc == 0 and ["Hopper", "sac", "2"] in [r[:3] for r in rows] and
              "read 4 results.csv:" in out, f"the table over loose folders: {out[:400]}")

        # --per-env: one more figure per env, listed; an algorithm keeps its colour in all.
        per_env = os.path.join(tmp, "per_env_out")
        rc, out, _ = run_plot(loose, "--per-env", "--out", per_env)
        wrote = out.split("wrote:")[-1].split()
        check(rc == 0 and sorted(os.path.basename(w) for w in wrote) ==
              ["learning_curves.png", "learning_curves_Ant.png", "learning_curves_Hopper.png",
               "smoothness.png"] and all(os.path.getsize(w) > 0 for w in wrote),
              f"--per-env writes and lists one figure per env: {wrote}")
        runs = plot.load_runs(loose)
        colors = plot.algo_colors(runs)
        hopper_only = {k: v for k, v in runs.items() if k[0] == "Hopper"}
        rec = Recorder()
        with rec.wrap("plot"):
            plot.draw_curves(hopper_only, [], os.path.join(tmp, "hopper.png"), colors)
        drawn = {k["label"].split(" (")[0]: k["color"] for _, k in rec.named("plot")}
        check(drawn == {"sac": colors["sac"]} and
              plot.algo_colors(hopper_only)["sac"] != colors["sac"],
              f"an env's own figure keeps the colours of the whole set: {drawn}")

        # A published point two run groups are compared with is drawn once, naming both; a point
        # of one group keeps that group's colour.
        row = {"algo": "acerac", "budget_steps": 250000.0, "label": "release", "return_mean": 1.0,
               "return_spread": 0.5, "implementation": "authors' code"}
        own = dict(row, algo="sac", implementation="RLlib")
        comparisons = [("Hopper", "defaults/acerac", row, [1.0]),
                       ("Hopper", "noise-value/acerac", row, [2.0]),
                       ("Hopper", "rllib/sac", own, [3.0]), ("Ant", "rllib/sac", own, [3.0])]
        colors = {"defaults/acerac": "C0", "noise-value/acerac": "C1", "rllib/sac": "C2"}
        rec = Recorder()
        import matplotlib.pyplot as pyplot_module
        fig, ax = pyplot_module.subplots()
        with rec.wrap("errorbar"):
            plot.draw_published(ax, comparisons, "Hopper", colors)
        pyplot_module.close(fig)
        bars = [(k["label"], k["color"]) for _, k in rec.named("errorbar")]
        check(bars == [("acerac: authors' code (for defaults/acerac, noise-value/acerac)", "0.45"),
                       ("rllib/sac: RLlib", "C2")],
              f"a shared published point once, naming both groups; another in its colour: {bars}")

        # Nothing to draw: one line, exit 2.
        empty = os.path.join(tmp, "empty")
        os.makedirs(empty)
        rc, out, err = run_plot(empty)
        check(rc == 2 and err.strip().count("\n") == 0 and "no results.csv" in err,
              f"an empty folder is refused in one line (exit {rc}): {err}")
        rc, _, err = run_plot(os.path.join(tmp, "missing"))
        check(rc == 2 and "is not a folder" in err, f"a missing folder: exit {rc}: {err}")
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
