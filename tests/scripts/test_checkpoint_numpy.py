#!/usr/bin/python3
"""A checkpoint opens from Python with numpy as docs/checkpoints.md says: the docs' own code block
runs on the checkpoint of a short PPO run, and what it reads agrees with what the run did (its
algorithm and env, its step, the previous checkpoint's step, a damaged copy refused).
usage: test_checkpoint_numpy.py ACERAC_BINARY"""
import os
import re
import subprocess
import sys
import tempfile

from script_checks import ROOT, Checks

check = Checks()


def docs_block():
    text = open(os.path.join(ROOT, "docs", "checkpoints.md")).read()
    section = text[text.index("## Opening a checkpoint from Python"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def read_with_docs_code(path):
    scope = {"path": path}
    exec(docs_block(), scope)
    return scope


def main():
    binary = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        run = os.path.join(tmp, "run")
        subprocess.run([binary, "train", "--algo", "ppo", "--env", "Pendulum", "--steps", "600",
                        "--horizon", "200", "--checkpoint-every", "300", "--eval-every", "300",
                        "--eval-episodes", "1", "--run-dir", run],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        scope = read_with_docs_code(os.path.join(run, "checkpoint.pt"))
        tensors, metadata = scope["tensors"], scope["metadata"]
        check(metadata.get("format") == "acerac-checkpoint", f"format {metadata.get('format')}")
        check(metadata.get("meta/algo") == "ppo" and metadata.get("meta/env") == "Pendulum",
              f"run named {metadata.get('meta/algo')} on {metadata.get('meta/env')}")
        check(scope["step"] == 600, f"step {scope['step']} (the run's 600)")
        counters = tensors["loop/counters"]
        check(str(counters.dtype) == "int64" and counters.shape == (5,), "loop/counters int64 [5]")
        actor = [k for k in tensors if k.startswith("agent/learner/") and k.endswith("weight")]
        check(len(actor) >= 3 and all(tensors[k].dtype.name == "float32" for k in actor),
              f"{len(actor)} float32 weight matrices under agent/learner/")
        check("crc32" in tensors and tensors["crc32"].shape == (1,), "the crc32 record")
        previous = read_with_docs_code(os.path.join(run, "checkpoint.prev.pt"))
        check(previous["step"] == 300, f"checkpoint.prev.pt at step {previous['step']} (300)")
        damaged = os.path.join(tmp, "damaged.pt")
        data = bytearray(open(os.path.join(run, "checkpoint.pt"), "rb").read())
        data[len(data) // 2] ^= 0x01
        open(damaged, "wb").write(data)
        try:
            read_with_docs_code(damaged)
            check(False, "a damaged copy is refused by the docs' code")
        except ValueError as e:
            check("checksum mismatch" in str(e), f"a damaged copy is refused: {e}")
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
