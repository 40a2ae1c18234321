#!/usr/bin/env python3
"""The core's rooms and who may include what (docs/extending.md#the-cores-rooms).

Each room of acerac/core/ includes only rooms on lower floors (or itself); the torch-free part
(base/, the env interface and registry) includes no LibTorch header; an algorithm (acerac/algorithm/,
baselines/) includes no run/ header; physics (envs/) and the renderer include only the torch-free
part. Prints one line per broken rule, naming the file, the line and the include; exit 1 if any.
usage: check_rooms.py ROOT
"""
import os
import re
import sys

# Floors, bottom first: a room may include its own floor's room and any lower floor.
FLOORS = {"base": 0, "archive": 1, "env": 2, "agent": 3, "noise": 4, "run": 4}
# The torch-free files: what physics, the renderer and the fuzzed readers build on.
TORCH_FREE = re.compile(r"^acerac/core/(base/.*|env/(env|scene|env_wrapper)\.h"
                        r"|env/(env_registry|time_feature|action_clip)\.(h|cpp))$")
ALGORITHM_ROOMS = {"base", "archive", "env", "agent", "noise"}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
TORCH_HEADER = re.compile(r"^(torch|ATen|c10|spdlog)/")


def sources(root, folder):
    for dirpath, _, names in os.walk(os.path.join(root, folder)):
        for name in sorted(names):
            if name.endswith((".h", ".cpp")):
                path = os.path.join(dirpath, name)
                yield os.path.relpath(path, root).replace(os.sep, "/")


def includes(root, rel):
    with open(os.path.join(root, rel), encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if m:
                yield number, m.group(1)


def core_room(include):
    """The room of a core header include ("acerac/core/agent/mlp.h" -> "agent"), else None."""
    m = re.match(r"^acerac/core/([a-z_]+)/", include)
    return m.group(1) if m else ("" if include.startswith("acerac/core/") else None)


def check_file(rel, include, problems, where):
    room = core_room(include)
    if rel.startswith("acerac/core/"):
        own = rel.split("/")[2]
        if own not in FLOORS:
            return
        if room == "":
            problems.append(f"{where}: {include} is not in a room of acerac/core/")
        elif room is not None and room != own:
            if room not in FLOORS:
                problems.append(f"{where}: {include} is in no known room")
            elif FLOORS[room] >= FLOORS[own]:
                problems.append(f"{where}: core/{own}/ may not include core/{room}/ ({include}): "
                                f"{room} is not on a lower floor")
        if TORCH_FREE.match(rel) and (TORCH_HEADER.match(include) or
                                      (room is not None and not TORCH_FREE.match(include))):
            problems.append(f"{where}: the torch-free {rel} includes {include}")
    elif rel.startswith(("acerac/algorithm/", "baselines/")) and "/tests/" not in rel:
        if room is not None and room not in ALGORITHM_ROOMS:
            problems.append(f"{where}: an algorithm may not include {include} (core/{room}/ is "
                            f"the run's; algorithms include core/agent, noise, env, archive, base)")
    elif rel.startswith(("envs/", "experiments/render/")) and "/bench/" not in rel:
        if room is not None and not TORCH_FREE.match(include):
            problems.append(f"{where}: physics and rendering are torch-free, but include {include}")


def check(root):
    problems = []
    for folder in ("acerac", "baselines", "envs", "experiments/render"):
        for rel in sources(root, folder):
            for number, include in includes(root, rel):
                check_file(rel, include, problems, f"{rel}:{number}")
    return problems


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip().splitlines()[-1])
    problems = check(sys.argv[1])
    for p in problems:
        print(p)
    print(f"{len(problems)} include(s) break the rooms' rules" if problems
          else "every include keeps to the rooms' rules")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
