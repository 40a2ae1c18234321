#!/usr/bin/python3
"""Behaviour identity: a fixed set of short runs (every algorithm on Pendulum and Hopper, one at
--time-scale 3, one with two envs on two threads) and, per run, the CRC-32 of results.csv without
its wall-time column and of every checkpoint record but the wall time. A refactoring must leave
every line of the digest as it was: the committed one (identity_digest.txt) was written by the
release build on the project's machines (an -O0 build rounds differently). OpenBLAS picks its
kernels by the CPU, so on another CPU (model, kernel, vector extensions) only the runs that do no
matrix products (the random agent's: envs, evaluation, checkpoint layout) are compared, and the
test says so.

usage: identity_digest.py ACERAC_BINARY            compare with identity_digest.txt
       identity_digest.py ACERAC_BINARY --write    write identity_digest.txt anew"""
import ctypes
import json
import os
import struct
import subprocess
import sys
import tempfile
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
GOLDEN = os.path.join(HERE, "identity_digest.txt")

SMALL = ["--hidden", "16,16"]
OFF_POLICY = SMALL + ["--learning-starts", "200", "--batch-size", "32", "--buffer-size", "5000"]
AGENT_FLAGS = {
    "random": [],
    "acer": OFF_POLICY,
    "acerac": OFF_POLICY,
    "sac": OFF_POLICY,
    "td3": OFF_POLICY,
    "ppo": SMALL + ["--horizon", "200", "--batch-size", "50", "--epochs", "2"],
}
# (name, env, algo, extra flags): Pendulum 600 steps, Hopper 400 (evaluations at 0 and the end).
RUNS = [(f"{algo}_{env}", env, algo, []) for env in ("Pendulum", "Hopper") for algo in AGENT_FLAGS]
RUNS += [
    ("acerac_Hopper_time_scale_3", "Hopper", "acerac", ["--time-scale", "3"]),
    ("sac_Hopper_two_envs_two_threads", "Hopper", "sac", ["--num-envs", "2", "--env-threads", "2"]),
]
# Records of the clock: the wall time, and the tables' sizes and line CRCs (rows hold wall times).
SKIPPED_RECORDS = {"loop/wall_time_s", "loop/results_bytes", "loop/results_line_crcs",
                   "loop/progress_bytes", "loop/progress_line_crcs"}


def results_crc(path):
    """CRC-32 of results.csv with the wall_time_s column removed."""
    lines = open(path).read().splitlines()
    drop = lines[0].split(",").index("wall_time_s")
    kept = [",".join(f for i, f in enumerate(line.split(",")) if i != drop) for line in lines]
    return zlib.crc32("\n".join(kept).encode())


def checkpoint_crcs(path):
    """{record: CRC-32 of dtype, shape and bytes} of a checkpoint (docs/checkpoints.md#format)."""
    data = open(path, "rb").read()
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8 : 8 + n])
    start = 8 + n
    out = {}
    for key, entry in sorted(header.items()):
        if key == "__metadata__":
            for name, text in sorted(entry.items()):
                out[name] = zlib.crc32(text.encode())
            continue
        if key in SKIPPED_RECORDS or key == "crc32":
            continue
        begin, end = entry["data_offsets"]
        described = f"{entry['dtype']}{entry['shape']}".encode()
        out[key] = zlib.crc32(data[start + begin : start + end], zlib.crc32(described))
    return out


def digest(binary):
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, env, algo, extra in RUNS:
            steps = "600" if env == "Pendulum" else "400"
            run_dir = os.path.join(tmp, name)
            cmd = [binary, "train", "--algo", algo, "--env", env, "--steps", steps,
                   "--eval-every", steps, "--eval-episodes", "2", "--checkpoint-every", steps,
                   "--seed", "7", "--update-threads", "1", "--run-dir", run_dir]
            cmd += AGENT_FLAGS[algo] + extra
            done = subprocess.run(cmd, capture_output=True, text=True)
            if done.returncode != 0:
                sys.exit(f"FAIL: {' '.join(cmd)}: exit {done.returncode}: {done.stderr[-500:]}")
            lines.append(f"{name} results.csv {results_crc(os.path.join(run_dir, 'results.csv')):08x}")
            for key, crc in checkpoint_crcs(os.path.join(run_dir, "checkpoint.pt")).items():
                lines.append(f"{name} {key} {crc:08x}")
    return lines


def cpu_model():
    """The CPU as the kernels see it: its model name, OpenBLAS's kernel choice and the vector
    extensions ATen dispatches on."""
    model, flags = "unknown", set()
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name") and model == "unknown":
            model = line.split(":", 1)[1].strip()
        if line.startswith("flags"):
            flags = set(line.split(":", 1)[1].split())
            break
    try:
        get = ctypes.CDLL("libblas.so.3").openblas_get_corename
        get.restype = ctypes.c_char_p
        blas = "OpenBLAS " + get().decode()
    except (OSError, AttributeError):
        blas = "BLAS unknown"
    vector = "+".join(f for f in ("avx2", "fma", "avx512f") if f in flags) or "no avx2"
    return f"{model}; {blas}; {vector}"


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    lines = digest(sys.argv[1])
    cpu = f"# cpu: {cpu_model()}"
    if "--write" in sys.argv[2:]:
        with open(GOLDEN, "w") as f:
            f.write("\n".join([cpu] + lines) + "\n")
        print(f"wrote {len(lines)} lines to {GOLDEN}")
        return
    want = open(GOLDEN).read().splitlines()
    written_on = want.pop(0)
    if written_on != cpu:
        print(f"note: the digest was written on '{written_on[7:]}', this is '{cpu[7:]}': "
              "comparing the random agent's runs only")
        lines = [l for l in lines if l.startswith("random_")]
        want = [l for l in want if l.startswith("random_")]
    if lines == want:
        print(f"ok: {len(RUNS)} runs, {len(lines)} digest lines as committed")
        return
    have, had = set(lines), set(want)
    for line in [l for l in want if l not in have][:10]:
        print(f"FAIL: committed, now different or gone: {line}")
    for line in [l for l in lines if l not in had][:10]:
        print(f"FAIL: new or changed: {line}")
    sys.exit(1)


if __name__ == "__main__":
    main()
