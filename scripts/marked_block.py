"""Generated blocks inside hand-written Markdown: the lines between a "<!-- NAME -->" and an
"<!-- end NAME -->" line belong to a script (experiments/evidence_tables.py, scripts/compare_noise),
which rewrites them from committed data; a test compares the block with the script's output.
"""
import os
import sys


class MissingBlock(Exception):
    pass


def markers(name):
    return f"<!-- {name} -->", f"<!-- end {name} -->"


def read_block(path, name):
    """The block's content (without its marker lines)."""
    begin, end = markers(name)
    text = open(path).read()
    if begin not in text or end not in text:
        raise MissingBlock(f"{path} has no '{begin}' ... '{end}' block")
    return text.split(begin, 1)[1].split(end, 1)[0].strip("\n")


def write_block(path, name, content):
    """Replaces the block's content; atomic (a temporary file renamed over the file)."""
    begin, end = markers(name)
    text = open(path).read()
    if begin not in text or end not in text:
        raise MissingBlock(f"{path} has no '{begin}' ... '{end}' block")
    head, rest = text.split(begin, 1)
    tail = rest.split(end, 1)[1]
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(f"{head}{begin}\n{content}\n{end}{tail}")
    os.replace(tmp, path)


def print_or_write(content, path, name, script):
    """A generating script's output: printed, or with `path` written into that file's block
    NAME; a file without the block (or unreadable) is one line naming SCRIPT and exit 2."""
    if not path:
        print(content)
        return
    try:
        write_block(path, name, content)
    except (OSError, MissingBlock) as e:
        print(f"{script}: {e}", file=sys.stderr)
        sys.exit(2)
    print(f"wrote the tables into {path}")
