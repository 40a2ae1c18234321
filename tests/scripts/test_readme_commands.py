#!/usr/bin/python3
"""Every command in the README's code blocks parses, so a new user's first copy and paste works.

Each shell line of a ``` / ```bash / ```sh block (backslash continuations joined, comments cut,
`&&`, `||`, `;` and `|` separating commands) is checked as follows:

- `acerac SUB ...` (also `build/release/experiments/acerac`) runs with `--dry-run` added when
  `acerac SUB --help` offers it (train does: it checks every option, the env and the algorithm),
  else with `--help`; it must exit 0. CLI11's `--help` does not reject an unknown flag, so every
  `--flag` of a --help run must also be one its help lists.
- A train line that reads a path an earlier README command makes (`--config runs/<run>/...`,
  `--resume DIR`), or a placeholder such as `<run>`, runs with `--help` only: the path is not
  there before that command has run.
- `scripts/TOOL ...` runs with `--help` added after its own arguments (so argparse still checks
  their values), must exit 0, and each of its flags must be one its help lists; flags after `--`
  go to `acerac train` and must be an option of some registered algorithm.
- A run folder, video or output folder that a command names is not created by the check.

The command `.ci/run` runs must be one of the README's lines (its test command).

Skipped, with the reason printed (SKIP below): `cd`; `sudo` (apt needs root and the network);
`scripts/setup` (installs packages as root) and `scripts/build` (it has no --help and would
configure and build); `bash .ci/run` (the whole suite, which this test is part of); and anything
that is neither acerac nor scripts/ (ctest, cmake, experiments/*.sh, which start long sweeps and
take no --help): the README's two commands exercise those end to end in CI.

usage: test_readme_commands.py ACERAC_BINARY"""
import os
import re
import shlex
import subprocess
import sys

from script_checks import ROOT, Checks

check = Checks()
BLOCK = re.compile(r"^[ \t]*```(\w*)[ \t]*\n(.*?)^[ \t]*```", re.M | re.S)
SHELL_LANGS = {"", "bash", "sh", "shell"}
SEPARATORS = {"&&", "||", ";", "|"}
# The train options whose value is a path that must exist before the run starts.
TRAIN_INPUTS = {"--config", "--resume", "--plugin"}
# Options naming what a command would write: the check must not leave it behind.
OUTPUTS = {"--run-dir", "--out", "--record", "--frames"}
SKIP = {
    "cd": "changes the directory only",
    "sudo": "needs root and the network (apt)",
    "scripts/setup": "installs Debian packages as root",
    "scripts/build": "has no --help: it would configure and build",
}


def readme_lines():
    """The shell lines of the README's code blocks, continuations joined, in order."""
    text = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    lines = []
    for lang, body in BLOCK.findall(text):
        if lang not in SHELL_LANGS:
            continue
        pending = ""
        for raw in body.splitlines():
            if raw.rstrip().endswith("\\"):
                pending += raw.rstrip()[:-1] + " "
                continue
            line = (pending + raw).strip()
            pending = ""
            if line and not line.startswith("#"):
                lines.append(line)
    return lines


def commands(line):
    """The commands of one line: token lists, split at the shell's command separators."""
    lexer = shlex.shlex(line, posix=True, punctuation_chars=";&|")
    lexer.whitespace_split = True
    lexer.commenters = "#"
    out, current = [], []
    for token in lexer:
        if token in SEPARATORS:
            out.append(current)
            current = []
        else:
            current.append(token)
    out.append(current)
    return [c for c in out if c]


def run(argv, env=None):
    """(exit code, stdout + stderr) of argv run from the repository root, as the README's are,
    with env (a line's leading VAR=value words) added to the environment."""
    try:
        p = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=120,
                           env=dict(os.environ, **(env or {})))
    except subprocess.TimeoutExpired:
        return -1, "timed out after 120 s"
    return p.returncode, p.stdout + p.stderr


def lists_flag(help_text, flag):
    return re.search(r"(?<![\w-])" + re.escape(flag) + r"(?![\w-])", help_text) is not None


def flags(args):
    return [a.split("=", 1)[0] for a in args if re.match(r"--?[A-Za-z]", a)]


def value_of(args, option):
    for i, a in enumerate(args):
        if a == option and i + 1 < len(args):
            return args[i + 1]
        if a.startswith(option + "="):
            return a.split("=", 1)[1]
    return None


class Acerac:
    """The binary's subcommands and their help (one `--help-all`, as each call loads LibTorch),
    and the algorithms' options, read only as far as a forwarded flag needs them."""

    def __init__(self, binary):
        self.binary = binary
        code, text = run([binary, "--help-all"])
        check(code == 0, f"acerac --help-all exits 0 (got {code})")
        self.top_help, _, rest = text.partition("Subcommands:")
        parts = re.split(r"^([a-z]+)\n", rest, flags=re.M)
        self.sub_help = dict(zip(parts[1::2], parts[2::2]))
        self.algos = None
        self.algo_help = ""

    def has_dry_run(self, sub):
        return lists_flag(self.sub_help.get(sub, ""), "--dry-run")

    def train_option(self, flag):
        """Whether some registered algorithm's `train --algo A --help` lists flag."""
        if self.algos is None:
            self.algos = run([self.binary, "algos", "--names"])[1].split()
        while not lists_flag(self.algo_help, flag) and self.algos:
            self.algo_help += run([self.binary, "train", "--algo", self.algos.pop(0), "--help"])[1]
        return lists_flag(self.algo_help, flag)


def missing_outputs(args):
    """The output paths a command names that do not exist yet, to check none appears."""
    paths = [value_of(args, o) for o in OUTPUTS]
    return [p for p in paths if p and not os.path.exists(os.path.join(ROOT, p))]


def check_acerac(acerac, shown, args, env, counts):
    sub = next((a for a in args if a in acerac.sub_help), None)
    if sub is None:
        check(False, f"{shown}: names no subcommand of acerac ({' '.join(acerac.sub_help)})")
        return
    why_help, run_args = None, list(args)
    if "--help" in args or "-h" in args:
        why_help = "asks for --help itself"
    elif not acerac.has_dry_run(sub):
        why_help = f"`acerac {sub}` has no --dry-run"
    else:
        needs = [value_of(args, o) for o in TRAIN_INPUTS]
        needs = [p for p in needs if p and not os.path.exists(os.path.join(ROOT, p))]
        if needs:
            why_help = f"reads {needs[0]}, which an earlier README command makes"
            # CLI11 reads a config file before it sees --help: leave the missing one out.
            for option in TRAIN_INPUTS:
                value = value_of(run_args, option)
                if value in needs:
                    i = run_args.index(option)
                    del run_args[i:i + 2]
        elif any("<" in a for a in args):
            why_help = "has a placeholder"
    added = [] if why_help == "asks for --help itself" else ["--help" if why_help else "--dry-run"]
    fresh = missing_outputs(args)
    code, out = run([acerac.binary] + run_args + added, env)
    mode = " ".join(added) or "as written"
    check(code == 0, f"{shown} [{mode}{'; ' + why_help if why_help else ''}]: exit {code}"
          + ("" if code == 0 else "\n" + out.strip()))
    if why_help:
        unknown = [f for f in flags(args) if not lists_flag(out, f)
                   and not lists_flag(acerac.top_help, f)]
        check(not unknown, f"{shown}: every flag is in its --help" +
              (f"; not listed: {' '.join(unknown)}" if unknown else ""))
    left = [p for p in fresh if os.path.exists(os.path.join(ROOT, p))]
    check(not left, f"{shown}: the check wrote nothing" + (f"; it made {left}" if left else ""))
    counts["help" if why_help else "dry-run"] += 1


def check_script(acerac, shown, tool, args, env, counts):
    path = os.path.join(ROOT, tool)
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        check(False, f"{shown}: {tool} is not an executable file of the repository")
        return
    own, forwarded = (args[:args.index("--")], args[args.index("--") + 1:]) if "--" in args \
        else (args, [])
    fresh = missing_outputs(own)
    code, out = run([path] + own + ["--help"], env)
    check(code == 0, f"{shown} [--help]: exit {code}" + ("" if code == 0 else "\n" + out.strip()))
    unknown = [f for f in flags(own) if not lists_flag(out, f)]
    check(not unknown, f"{shown}: every flag is in its --help" +
          (f"; not listed: {' '.join(unknown)}" if unknown else ""))
    if forwarded:
        unknown = [f for f in flags(forwarded) if not acerac.train_option(f)]
        check(not unknown, f"{shown}: every flag after -- is an acerac train option" +
              (f"; not an option: {' '.join(unknown)}" if unknown else ""))
    left = [p for p in fresh if os.path.exists(os.path.join(ROOT, p))]
    check(not left, f"{shown}: the check wrote nothing" + (f"; it made {left}" if left else ""))
    counts["help"] += 1


def main():
    acerac = Acerac(sys.argv[1])
    counts = {"dry-run": 0, "help": 0, "skipped": 0}
    lines = readme_lines()
    # The README says its test command is what CI runs: the two must not drift apart.
    ci = [row.strip() for row in open(os.path.join(ROOT, ".ci", "run"))
          if row.strip() and not row.startswith(("#", "set ", "cd "))]
    check(ci and ci[-1] in lines, f".ci/run runs a README command: {ci[-1] if ci else '(none)'}")
    for line in lines:
        for tokens in commands(line):
            env = {}
            while tokens and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*=.*", tokens[0]):
                name, _, value = tokens.pop(0).partition("=")
                env[name] = value  # VAR=value before a command is its environment
            if not tokens:
                continue
            shown = " ".join(tokens)
            cmd = tokens[0]
            reason = SKIP.get(cmd)
            if cmd == "bash" and tokens[1:2] == [".ci/run"]:
                reason = "the whole test suite, which this test is part of"
            elif reason is None and os.path.basename(cmd) != "acerac" \
                    and not cmd.startswith("scripts/"):
                reason = "neither acerac nor scripts/"
            if reason:
                print(f"skip: {shown} ({reason})")
                counts["skipped"] += 1
            elif os.path.basename(cmd) == "acerac":
                check_acerac(acerac, shown, tokens[1:], env, counts)
            else:
                check_script(acerac, shown, cmd, tokens[1:], env, counts)
    checked = counts["dry-run"] + counts["help"]
    check(counts["dry-run"] > 0 and checked >= 5,
          f"{checked} README commands checked ({counts['dry-run']} with --dry-run, "
          f"{counts['help']} with --help), {counts['skipped']} skipped")
    sys.exit(check.exit_code())


if __name__ == "__main__":
    main()
