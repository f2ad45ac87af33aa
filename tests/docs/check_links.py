#!/usr/bin/env python3
"""The repository's documents stand on their own (issue 19, point 6).

Someone who clones the repository has nothing beside it, so:
  1. every relative Markdown link in a tracked .md file ([text](target), ![alt](target) and
     [ref]: target; code spans and fenced blocks are not links) resolves to a tracked file or
     folder inside the repository, and a #fragment to a heading of the page it names;
  2. no tracked file names the machine's shared folder or the work tree of one machine (the
     two strings are spelled in pieces below, so that this file does not name them);
  3. with --sim-arm BIN: every option of `BIN --help` is documented in drivers/SIM_ARM.md, the
     page the README sends readers to for them.
Before the repository, the checker runs itself on a small tree with one fault of each kind and
fails unless it finds exactly those. Exit 0 when all holds; 1 with one line per fault.
Hand-written rather than a link checker from PyPI: Debian's python3 alone runs it, offline.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import unicodedata
import urllib.parse

FORBIDDEN = ("../" + "shared", "/" + "work/")

FENCE = re.compile(r"^\s*(```|~~~)")
CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+?\1")
INLINE_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+\"[^\"]*\")?\s*\)")
REFERENCE = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$")
HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


def tracked_files(repo):
    """Tracked paths, relative and with '/'; without git (a source archive): every file."""
    try:
        out = subprocess.run(["git", "-C", repo, "ls-files", "-z"], check=True,
                             capture_output=True).stdout
        return sorted(p for p in out.decode().split("\0") if p)
    except (OSError, subprocess.CalledProcessError):
        paths = []
        for root, dirs, files in os.walk(repo):
            dirs[:] = [d for d in dirs if d not in (".git", "node_modules") and
                       not d.startswith("build")]
            for f in files:
                paths.append(os.path.relpath(os.path.join(root, f), repo).replace(os.sep, "/"))
        return sorted(paths)


def prose_lines(text):
    """(line number, line) outside fenced code blocks, with code spans blanked."""
    fenced = False
    for number, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            yield number, CODE_SPAN.sub("", line)


def slug(heading):
    """GitHub's anchor of a heading: markup dropped, lower case, punctuation dropped, spaces
    to hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)
    text = text.replace("`", "").lower()
    kept = "".join(c for c in text if c in " -_" or unicodedata.category(c)[0] in "LNM")
    return kept.replace(" ", "-")


def anchors(text):
    seen, result = {}, set()
    for _, line in prose_lines(text):
        m = HEADING.match(line)
        if not m:
            continue
        base = slug(m.group(2))
        n = seen.get(base, 0)
        seen[base] = n + 1
        result.add(base if n == 0 else f"{base}-{n}")
    return result


def links(text):
    for number, line in prose_lines(text):
        for m in INLINE_LINK.finditer(line):
            yield number, m.group(1)
        m = REFERENCE.match(line)
        if m:
            yield number, m.group(1)


def check(repo):
    files = tracked_files(repo)
    tracked = set(files)
    folders = {"/".join(p.split("/")[:i]) for p in files for i in range(1, p.count("/") + 1)}
    faults = []
    texts = {}
    for path in files:
        full = os.path.join(repo, path)
        if os.path.islink(full) or not os.path.isfile(full):
            continue
        with open(full, "rb") as f:
            data = f.read()
        if b"\0" in data[:8192]:
            continue
        text = data.decode("utf-8", errors="replace")
        texts[path] = text
        for number, line in enumerate(text.splitlines(), 1):
            for needle in FORBIDDEN:
                if needle in line:
                    faults.append(f"{path}:{number}: names {needle!r}, outside the repository")
    for path in (p for p in files if p.endswith(".md") and p in texts):
        here = os.path.dirname(path)
        for number, target in links(texts[path]):
            if not target or SCHEME.match(target) or target.startswith("//"):
                continue
            where, _, fragment = target.partition("#")
            where = urllib.parse.unquote(where.partition("?")[0])
            if where.startswith("/"):
                faults.append(f"{path}:{number}: {target}: an absolute path; link relatively")
                continue
            resolved = os.path.normpath(os.path.join(here, where)).replace(os.sep, "/")
            if where == "":
                resolved = path
            if resolved == ".." or resolved.startswith("../"):
                faults.append(f"{path}:{number}: {target}: leads outside the repository")
                continue
            if resolved not in tracked and resolved not in folders and resolved != ".":
                faults.append(f"{path}:{number}: {target}: no tracked file or folder {resolved}")
                continue
            if fragment and resolved.endswith(".md") and resolved in texts:
                if urllib.parse.unquote(fragment).lower() not in anchors(texts[resolved]):
                    faults.append(f"{path}:{number}: {target}: no heading #{fragment} in "
                                  f"{resolved}")
    return faults


def check_sim_arm(repo, binary):
    usage = subprocess.run([binary, "--help"], check=True, capture_output=True,
                           text=True).stdout
    flags = sorted(set(re.findall(r"(?<![\w-])--[a-z][a-z-]*", usage)) - {"--help"})
    with open(os.path.join(repo, "drivers", "SIM_ARM.md"), encoding="utf-8") as f:
        page = f.read()
    missing = [flag for flag in flags if not re.search(re.escape(flag) + r"(?![a-z-])", page)]
    faults = [f"drivers/SIM_ARM.md: {flag} of `springtune-sim-arm --help` is not documented"
              for flag in missing]
    if not flags:
        faults.append(f"{binary} --help named no option")
    return faults


def self_test():
    """One fault of each kind in a small tree, and what must not count."""
    pages = {
        "README.md": "# Top\n\n[ok](docs/a.md#a-heading) [folder](docs/) [up](../x.md)\n"
                     "[gone](docs/missing.md) [anchor](docs/a.md#nowhere) [web](https://x.org)\n"
                     "`[code](nowhere.md)`\n\n```\n[fenced](nowhere.md)\n```\n",
        "docs/a.md": "# A heading\n\n[back](../README.md#top) [self](#a-heading)\n[r]: b.md\n",
        "notes.txt": "see " + FORBIDDEN[1] + "main\n",
    }
    with tempfile.TemporaryDirectory() as tree:
        for name, text in pages.items():
            os.makedirs(os.path.join(tree, os.path.dirname(name)), exist_ok=True)
            with open(os.path.join(tree, name), "w", encoding="utf-8") as f:
                f.write(text)
        got = sorted(check(tree))
    expected = sorted([
        "README.md:3: ../x.md: leads outside the repository",
        "README.md:4: docs/missing.md: no tracked file or folder docs/missing.md",
        "README.md:4: docs/a.md#nowhere: no heading #nowhere in docs/a.md",
        "docs/a.md:4: b.md: no tracked file or folder docs/b.md",
        "notes.txt:1: names " + repr(FORBIDDEN[1]) + ", outside the repository",
    ])
    if got != expected:
        return ["self-test: the checker found\n  " + "\n  ".join(got) + "\ninstead of\n  " +
                "\n  ".join(expected)]
    return []


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repo", required=True, help="the repository's top folder")
    parser.add_argument("--sim-arm", help="springtune-sim-arm, to check its flags' page")
    args = parser.parse_args()
    faults = self_test()
    if not faults:
        faults = check(args.repo)
        if args.sim_arm:
            faults += check_sim_arm(args.repo, args.sim_arm)
    for fault in faults:
        print(fault)
    if faults:
        print(f"{len(faults)} fault(s)", file=sys.stderr)
        return 1
    print("every relative link resolves inside the repository; nothing names a path outside it")
    return 0


if __name__ == "__main__":
    sys.exit(main())
