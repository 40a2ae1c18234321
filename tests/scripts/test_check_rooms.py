#!/usr/bin/env python3
"""tests/check_rooms.py catches each kind of broken rule: a copy of the sources passes, and each
copy with one include added that breaks one rule fails, naming the file it was added to."""
import os
import shutil
import subprocess
import sys
import tempfile

from script_checks import ROOT, Checks

CHECKER = os.path.join(ROOT, "tests", "check_rooms.py")
FOLDERS = ("acerac", "baselines", "envs", "experiments/render")
# (file, include added at its top, what the rule is)
BREAKS = [
    ("baselines/sac/sac.cpp", '"acerac/core/run/trainer.h"', "an algorithm includes the run"),
    ("acerac/algorithm/acerac_agent.cpp", '"acerac/core/run/smoothness.h"',
     "ACERAC includes the run"),
    ("acerac/core/agent/mlp.h", '"acerac/core/run/smoothness.h"', "a room includes a higher one"),
    ("acerac/core/noise/noise.h", '"acerac/core/run/trainer.h"',
     "a room includes one on its own floor"),
    ("acerac/core/base/strings.h", "<torch/torch.h>", "the torch-free base includes LibTorch"),
    ("acerac/core/env/env.h", '"acerac/core/env/vec_env.h"',
     "the torch-free env interface includes the VecEnv"),
    ("envs/classic/pendulum.cpp", '"acerac/core/agent/agent.h"', "physics includes an agent"),
    ("acerac/core/run/trainer.cpp", '"acerac/core/trainer.h"', "an include outside the rooms"),
]


def run(root):
    p = subprocess.run([sys.executable, CHECKER, root], capture_output=True, text=True)
    return p.returncode, p.stdout


def copy_sources(dest):
    for folder in FOLDERS:
        shutil.copytree(os.path.join(ROOT, folder), os.path.join(dest, folder),
                        ignore=shutil.ignore_patterns("configs", "data", "*.ini", "*.xml"))


def main():
    check = Checks()
    with tempfile.TemporaryDirectory() as tmp:
        clean = os.path.join(tmp, "clean")
        copy_sources(clean)
        rc, out = run(clean)
        check(rc == 0, f"the sources as they are pass (exit {rc}): {out.strip()[-200:]}")
        for rel, include, rule in BREAKS:
            broken = os.path.join(tmp, "broken")
            shutil.rmtree(broken, ignore_errors=True)
            copy_sources(broken)
            path = os.path.join(broken, rel)
            with open(path, encoding="utf-8") as f:
                text = f.read()
            with open(path, "w", encoding="utf-8") as f:
                f.write(f"#include {include}\n" + text)
            rc, out = run(broken)
            named = any(line.startswith(f"{rel}:1:") for line in out.splitlines())
            check(rc == 1 and named, f"{rule}: exit {rc}, the line names {rel}:1 ({named})")
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
