#!/usr/bin/python3
"""experiments/zoo_tables.py on fake zoo runs with known evaluations: ours is the mean ± sd over
the seeds that reached the budget of the evaluation at it, each seed listed, the published cell
sb3_zoo.csv's row of the same exploration (read here independently), the ratio and the ± 2 sd
mark right; a run short of the budget is left out; a stale explanation and a file without the
block are refused with exit 2; and experiments/results/README.md's block is the committed runs'."""
import csv
import os
import subprocess
import sys
import tempfile

from script_checks import ROOT, Checks

check = Checks()
SCRIPT = os.path.join(ROOT, "experiments", "zoo_tables.py")
published = {}
with open(os.path.join(ROOT, "experiments", "published", "sb3_zoo.csv")) as f:
    for r in csv.DictReader(f):
        kind = "gSDE" if r["variant"].startswith("gSDE") else "Gaussian"
        published[(r["env"], r["algo"], kind)] = (float(r["return_mean"]),
                                                  float(r["return_spread"]))


def write_run(folder, evaluations):
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "results.csv"), "w") as f:
        f.write("time_step,eval_return_mean,eval_return_std\n")
        for step, ret in evaluations:
            f.write(f"{step},{ret},1\n")


def row(out, start):
    line = next((l for l in out.splitlines() if l.startswith(start)), None)
    return [c.strip() for c in line.split("|")[1:-1]] if line else None


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)


with tempfile.TemporaryDirectory() as tmp:
    hopper_gsde, _ = published[("Hopper", "ppo", "gSDE")]
    # Hopper gSDE: two seeds at the published mean -/+ 100 (inside), one stopped at 1M.
    write_run(f"{tmp}/ppo/Hopper/ppo/seed0", [(0, 5), (1990000, 0), (2000000, hopper_gsde - 100)])
    write_run(f"{tmp}/ppo/Hopper/ppo/seed1", [(0, 5), (2000000, hopper_gsde + 100)])
    write_run(f"{tmp}/ppo/Hopper/ppo/seed2", [(0, 5), (1000000, 9999)])
    # Ant Gaussian: one seed far below (outside ± 2 sd).
    write_run(f"{tmp}/ppo_white/Ant/ppo/seed0", [(0, 5), (2000000, 100)])
    write_run(f"{tmp}/sac/Hopper/sac/seed0", [(0, 5), (140000, 1), (150000, 1500)])
    write_run(f"{tmp}/sac/Hopper/sac/seed1", [(0, 5), (150000, 2500), (160000, 7)])
    res = run("--results", tmp)
    check(res.returncode == 0, f"exits 0 ({res.stderr.strip()})")
    out = res.stdout
    r = row(out, "| Hopper | gSDE")
    pm, ps = published[("Hopper", "ppo", "gSDE")]
    sd = (2 * 100 ** 2) ** 0.5  # the sample sd of mean -/+ 100
    check(r is not None and r[2] == f"{hopper_gsde:.0f} ± {sd:.0f} (2)" and
          r[3] == f"{hopper_gsde - 100:.0f}, {hopper_gsde + 100:.0f}",
          f"Hopper gSDE: the two seeds at 2M, the one at 1M left out: {r}")
    check(r is not None and r[4].startswith(f"{pm:.0f} ± {ps:.0f} ") and r[5] == "1.00" and
          r[6] == "", f"Hopper gSDE: the zoo's gSDE row, ratio 1.00, inside: {r}")
    r = row(out, "| Ant | Gaussian")
    pm, ps = published[("Ant", "ppo", "Gaussian")]
    check(r is not None and r[2] == "100 (1)" and r[4].startswith(f"{pm:.0f} ± {ps:.0f} ") and
          r[5] == f"{100 / pm:.2f}" and r[6] == "outside ± 2 sd",
          f"Ant Gaussian: the zoo's Gaussian row, one seed, outside: {r}")
    r = row(out, "| Walker2D | gSDE")
    check(r is not None and r[2] == "not run yet", f"no runs: not run yet: {r}")
    r = row(out, "| gSDE (`zoo`) |")
    check(r is not None and r[1] == "2000 ± 707 (2)" and r[2] == "1500, 2500",
          f"SAC Hopper gSDE: the evaluations at 150k: {r}")
    check(out.count("| ") > 10 and "2422 ± 168 at 1M" in out, "SAC's 1M point given for reference")

    # A stale explanation: a cell inside the published spread.
    sys.path.insert(0, os.path.join(ROOT, "experiments"))
    from importlib.machinery import SourceFileLoader
    module = SourceFileLoader("zoo_tables", SCRIPT).load_module()
    module.EXPLAINED[("Hopper", "gSDE (`zoo`)")] = "stale"
    try:
        module.ppo_table(tmp)
        check(False, "a stale explanation is refused")
    except module.comparison.TableError as e:
        check("Hopper / gSDE" in str(e), f"a stale explanation is refused ({e})")

    doc = os.path.join(tmp, "doc.md")
    with open(doc, "w") as f:
        f.write("a\n<!-- zoo tables -->\nold\n<!-- end zoo tables -->\nb\n")
    res = run("--results", tmp, "--write", doc)
    text = open(doc).read()
    check(res.returncode == 0 and text == "a\n<!-- zoo tables -->\n" + out.rstrip("\n") +
          "\n<!-- end zoo tables -->\nb\n", "--write replaces the block only")
    with open(doc, "w") as f:
        f.write("none\n")
    res = run("--results", tmp, "--write", doc)
    check(res.returncode == 2 and "zoo tables" in res.stderr and open(doc).read() == "none\n",
          f"--write to a file without the block: exit 2, file unchanged ({res.stderr.strip()})")

# The committed runs' tables are experiments/results/README.md's block.
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import marked_block  # noqa: E402
res = run()
block = marked_block.read_block(os.path.join(ROOT, "experiments", "results", "README.md"),
                                "zoo tables")
check(res.returncode == 0 and block == res.stdout.rstrip("\n"),
      "experiments/results/README.md holds the current zoo tables (run experiments/zoo_tables.py "
      "--write experiments/results/README.md)")
sys.exit(check.exit_code())
