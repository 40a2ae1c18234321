#!/usr/bin/python3
"""Every `docs/FILE.md#anchor` that code, scripts or docs cite names an existing file and heading
(GitHub's anchor rule: lower case, punctuation dropped, spaces to hyphens), every source path a
Markdown file quotes (`acerac/core/agent/mlp.h`, `acerac/core/base/thread_pool.*`, `x.h/.cpp`)
exists, and nothing cites material outside the repository.

usage: check_doc_links.py REPO_ROOT"""
import glob
import os
import re
import subprocess
import sys

root = sys.argv[1] if len(sys.argv) > 1 else "."
files = subprocess.run(["git", "-C", root, "ls-files"], capture_output=True, text=True,
                       check=True).stdout.split()
sources = [f for f in files if re.search(r"\.(cpp|h|py|sh|md|cmake|txt|in)$|^scripts/", f)]


def anchors(path):
    found = set()
    for line in open(path, encoding="utf-8"):
        m = re.match(r"#+\s+(.*)", line)
        if m:
            heading = re.sub(r"[^\w\- ]", "", m.group(1).strip().lower())
            found.add(heading.replace(" ", "-"))
    return found


cache, bad = {}, []
for f in sources:
    path = os.path.join(root, f)
    if not os.path.isfile(path):
        continue
    text = open(path, encoding="utf-8", errors="replace").read()
    for n, line in enumerate(text.splitlines(), 1):
        if "../shared/" in line and f != "tests/check_doc_links.py":
            bad.append(f"{f}:{n}: cites ../shared/, which is outside the repository")
        for doc, anchor in re.findall(r"\b(docs/[\w\-/]+\.md)#([\w\-]+)", line):
            if doc == "docs/FILE.md":  # the placeholder in this check's own description
                continue
            target = os.path.join(root, doc)
            if not os.path.isfile(target):
                bad.append(f"{f}:{n}: {doc} does not exist")
                continue
            if doc not in cache:
                cache[doc] = anchors(target)
            if anchor not in cache[doc]:
                bad.append(f"{f}:{n}: {doc} has no heading for #{anchor}")
# Source paths quoted in Markdown: a file that moved leaves its old path in the prose.
QUOTED_PATH = r"`((?:acerac|baselines|envs|experiments|scripts|tests|cmake)/[\w./*\-]+)`"
for f in [f for f in files if f.endswith(".md")]:
    for n, line in enumerate(open(os.path.join(root, f), encoding="utf-8"), 1):
        for quoted in re.findall(QUOTED_PATH, line):
            if "myalgo" in quoted:  # the example algorithm a reader is about to write
                continue
            for path in re.sub(r"\.(h|cpp)/\.(h|cpp)$", r".\1 \g<0>", quoted).split(" ")[:1]:
                if not glob.glob(os.path.join(root, path)):
                    bad.append(f"{f}:{n}: quotes {quoted}, which does not exist")
print("\n".join(bad) if bad else f"ok: every docs/ link in {len(sources)} files resolves")
sys.exit(1 if bad else 0)
