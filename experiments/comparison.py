"""Our runs against a published number: what the results tables share
(experiments/evidence_tables.py, experiments/zoo_tables.py).

A row of such a table is one variant of ours on one env at one budget: our value per seed, read
as the published number was read (scripts/published_rule.py: a window mean for RLlib's rows, the
evaluation at the budget otherwise), their mean ± sd, the published mean ± spread, the ratio, and
a mark when ours lies outside the published mean ± 2 spreads, with its explanation if one is
known. A known explanation for a cell that is no longer outside stops the table: it is stale.
"""
import csv
import glob
import math
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import published_rule  # noqa: E402  (the rule ours is read by, shared with scripts/plot)

PUBLISHED = os.path.join(ROOT, "experiments", "published")


class TableError(Exception):
    """A table that cannot be made as it stands; the message is one line."""


def evaluations(path):
    with open(path) as f:
        return [(float(r["time_step"]), float(r["eval_return_mean"])) for r in csv.DictReader(f)]


def seed_runs(folder):
    """{seed: results.csv path} of the runs FOLDER/seed<S>/."""
    runs = {}
    for path in glob.glob(os.path.join(folder, "seed*", "results.csv")):
        runs[int(re.search(r"seed(\d+)", path).group(1))] = path
    return runs


def published_row(file, algo, env, budget, variant=None):
    """The row of experiments/published/FILE.csv for (env, algo, budget) at time scale 1; with
    `variant`, the one whose variant column starts with it. None when there is none."""
    if file is None:
        return None
    with open(os.path.join(PUBLISHED, file + ".csv")) as f:
        for r in csv.DictReader(f):
            if (r["env"], r["algo"], r["time_scale"], float(r["budget_steps"])) == \
                    (env, algo, "1", budget) and \
                    (variant is None or r["variant"].startswith(variant)):
                return r
    return None


def seed_values(runs, budget, pub):
    """{seed: our value at `budget`} by the published row's protocol; runs that have not reached
    the budget are left out."""
    protocol = pub["protocol"] if pub else ""
    values = {}
    for seed, path in sorted(runs.items()):
        try:
            v = published_rule.our_value(protocol, budget, evaluations(path))
        except published_rule.ProtocolError as e:
            raise TableError(str(e))
        if v is not None:
            values[seed] = v
    return values


def mean_sd(values):
    m = sum(values) / len(values)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else 0
    return m, sd


def cells(per_seed, pub, name, explanation=None, note=""):
    """One row's cells: ours (mean ± sd, seeds), each seed, published, ratio, mark. `name` names
    the cell in the error about a stale explanation."""
    if not per_seed:
        ours, seeds = "not run yet", ""
    else:
        m, sd = mean_sd(list(per_seed.values()))
        # One seed has no sample sd: none is shown rather than a spread of 0.
        spread = f" ± {sd:.0f}" if len(per_seed) > 1 else ""
        ours = f"{m:.0f}{spread} ({len(per_seed)})"
        seeds = ", ".join(f"{v:.0f}" for v in per_seed.values())
    if pub:
        pm, ps = float(pub["return_mean"]), float(pub["return_spread"])
        published = f"{pm:.0f} ± {ps:.0f} ({pub['seeds']})"
    else:
        published = "—"
    ratio, mark = "", note
    if pub and per_seed:
        ratio = f"{m / pm:.2f}" if pm > 0 else "n/a"
        outside = abs(m - pm) > 2 * ps
        if explanation and not outside:
            raise TableError(f"EXPLAINED has {name}, which is inside the published ± 2 sd")
        if outside:
            mark = "outside ± 2 sd" + (f": {explanation}" if explanation else "") + \
                (f"; {note}" if note else "")
    return [ours, seeds, published, ratio, mark]


def build_or_exit(build, script):
    """build()'s tables, or one line naming SCRIPT and exit 2 when they cannot be made."""
    try:
        return build()
    except TableError as e:
        print(f"{script}: {e}", file=sys.stderr)
        sys.exit(2)
