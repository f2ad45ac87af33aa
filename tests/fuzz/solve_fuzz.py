#!/usr/bin/python3
"""Solve-level fuzzer (issue 18): the examples' tasks, mutated, through the real `springtune solve`.

Each case takes one task of examples/ (its time limits cut to half the bound), applies one to three mutations (a number scaled by a power
of ten or negated or zeroed, a member dropped, a member written twice in the text, a value's type
swapped for another's, an array emptied or lengthened) and runs `springtune solve -` on it with a
wall-time bound. A case fails when the CLI dies of a signal, runs past the bound, exits 0 without
a result document, or exits non-zero without the contract's error document on stderr
({"error": {"code", "message", "path"}}, with a path for an error about a field). The run is
reproducible from its seed; each failing case is written to --failures DIR for a regression test.
ctest runs it short (tests/fuzz/CMakeLists.txt); bench/README.md has the long run.
Hand-written rather than a library's: Debian 12 packages no JSON-aware mutation fuzzer.
"""
import argparse
import copy
import json
import os
import random
import subprocess
import sys
import time

# Codes of errors that blame one field of the task: those must say which (proto/README.md).
FIELD_CODES = {"invalid_value", "type_error", "unknown_field", "missing_field"}


def nodes(doc, path=()):
    """Every (container, key, path) below doc."""
    if isinstance(doc, dict):
        for key in list(doc):
            yield doc, key, path + (key,)
            yield from nodes(doc[key], path + (key,))
    elif isinstance(doc, list):
        for index in range(len(doc)):
            yield doc, index, path + (index,)
            yield from nodes(doc[index], path + (index,))


def mutate_number(value, rng):
    choice = rng.randrange(4)
    if choice == 0:
        return value * 10.0 ** rng.choice([-12, -6, -3, 3, 6, 10, 100, 300])
    if choice == 1:
        return -value
    if choice == 2:
        return 0
    return rng.choice([2**31, 2**63, 2**64, -1, 1e308, 5e-324])


def swap_type(value, rng):
    options = [None, True, "x", 1.5, [], {}, [1, 2], {"a": 1}]
    options = [o for o in options if type(o) is not type(value)]
    return rng.choice(options)


def mutate(doc, rng):
    """One mutation in place; returns text to append a duplicate member with, or None."""
    places = list(nodes(doc))
    if not places:
        return None
    numbers = [p for p in places if isinstance(p[0][p[1]], (int, float))
               and not isinstance(p[0][p[1]], bool)]
    if numbers and rng.random() < 0.6:
        # Most cases scale a number: valid tasks with absurd values are what ran for minutes.
        container, key, _ = rng.choice(numbers)
        container[key] = mutate_number(container[key], rng)
        return None
    container, key, _ = rng.choice(places)
    value = container[key]
    op = rng.randrange(5)
    if op == 0 and isinstance(value, (int, float)) and not isinstance(value, bool):
        container[key] = mutate_number(value, rng)
    elif op == 1 and isinstance(container, dict):
        del container[key]
    elif op == 1 and isinstance(container, list):
        container.pop(key)
    elif op == 2 and container is doc:
        return key
    elif op == 3 and isinstance(value, list):
        container[key] = [] if rng.random() < 0.5 else value * rng.choice([2, 50])
    else:
        container[key] = swap_type(value, rng)
    return None


def with_time_limits(task, seconds):
    """The task with its own time limits at most `seconds` (proto/README.md: solver.time_limit of
    an optimize task, integration.time_limit of any): a case past the bound is then a limit
    not honoured, not a legitimately long solve (the defaults are 120 s and 60 s)."""
    doc = copy.deepcopy(task)
    optimize = doc.get("trajectory", {}).get("optimize")
    if isinstance(optimize, dict):
        solver = optimize.setdefault("solver", {})
        solver["time_limit"] = min(solver.get("time_limit", seconds), seconds)
    integration = doc.setdefault("integration", {})
    integration["time_limit"] = min(integration.get("time_limit", seconds), seconds)
    return doc


def case_text(task, rng):
    doc = copy.deepcopy(task)
    duplicates = []
    for _ in range(rng.randint(1, 2)):
        key = mutate(doc, rng)
        if key is not None:
            duplicates.append(key)
    text = json.dumps(doc)
    for key in duplicates:
        if key in doc and len(text) > 2:
            # A top-level member written twice: the parser must refuse it or take one.
            text = "{" + json.dumps(key) + ": " + json.dumps(doc[key]) + ", " + text[1:]
    return text


def judge(returncode, stdout, stderr):
    """None when the answer is acceptable, else what is wrong."""
    if returncode < 0:
        return "killed by signal %d" % -returncode
    if returncode == 0:
        try:
            result = json.loads(stdout)
        except ValueError:
            return "exit 0 without a result document"
        return None if isinstance(result, dict) else "exit 0 without a result document"
    # The CLI prints the error document indented, after any warnings: the last "{" at the start
    # of a line opens it.
    lines = stderr.rstrip().splitlines()
    for start in reversed([i for i, line in enumerate(lines) if line.startswith("{")]):
        try:
            doc = json.loads("\n".join(lines[start:]))
        except ValueError:
            continue
        error = doc.get("error") if isinstance(doc, dict) else None
        if not isinstance(error, dict) or not error.get("code") or not error.get("message"):
            return "exit %d with an error document lacking code or message" % returncode
        if error["code"] in FIELD_CODES and not error.get("path"):
            return "exit %d: a %s error without the field's path" % (returncode, error["code"])
        return None
    return "exit %d without an error document" % returncode


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cli", required=True, help="the springtune binary")
    parser.add_argument("--examples", required=True, help="the folder of example tasks")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--cases", type=int, default=1000000, help="at most this many cases")
    parser.add_argument("--budget", type=float, default=40.0,
                        help="start no case after this many seconds")
    parser.add_argument("--bound", type=float, default=20.0, help="wall time of one case, s")
    parser.add_argument("--failures", default="", help="write each failing case here")
    args = parser.parse_args()

    cli = os.path.abspath(args.cli)
    rng = random.Random(args.seed)
    tasks = []
    for name in sorted(os.listdir(args.examples)):
        if name.endswith(".json"):
            with open(os.path.join(args.examples, name)) as f:
                # Half the bound: the springs and the sampling come after the optimiser's limit.
                tasks.append((name, with_time_limits(json.load(f), args.bound / 2)))
    start = time.monotonic()
    ran = 0
    solved = 0
    failures = []
    while ran < args.cases and time.monotonic() - start < args.budget:
        name, task = rng.choice(tasks)
        text = case_text(task, rng)
        ran += 1
        began = time.monotonic()
        try:
            # The examples name robot files relative to their folder.
            done = subprocess.run([cli, "solve", "-"], input=text, capture_output=True,
                                  text=True, timeout=args.bound, cwd=args.examples)
            problem = judge(done.returncode, done.stdout, done.stderr)
            solved += done.returncode == 0
        except subprocess.TimeoutExpired:
            problem = "ran past %.0f s" % args.bound
        if problem:
            failures.append((name, problem))
            print("case %d (%s, %.1f s): %s" % (ran, name, time.monotonic() - began, problem))
            if args.failures:
                os.makedirs(args.failures, exist_ok=True)
                with open(os.path.join(args.failures, "case-%d-%d.json" % (args.seed, ran)),
                          "w") as f:
                    f.write(text)
    print("solve fuzzer: %d cases in %.0f s (seed %d): %d solved, %d refused with their error, "
          "%d failed" % (ran, time.monotonic() - start, args.seed, solved,
                         ran - solved - len(failures), len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
