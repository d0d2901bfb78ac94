#!/usr/bin/env python3
"""Worst-case stack of a function of the flight library from GCC's -fcallgraph-info=su.

usage: stack_usage.py DIR ROOT [--limit BYTES]
Reads DIR/*.ci (VCG call graphs with per-function frame sizes), walks every call path
from ROOT, prints the deepest one and its total in bytes. Functions outside the library
(libm, built-ins) have no frame information; they are listed and counted as 0, which is
stated in the output. Exit 1 when the total exceeds --limit, or on recursion, or when a
frame is dynamic (alloca/VLA).

Indirect calls: GCC's graph sends every call through a function pointer to one placeholder,
__indirect_call. The library makes such calls only through its scheme table
(firmware/src/gis_scheme.h), whose targets are the functions of the gis_scheme_*.c modules;
the placeholder is therefore taken to call every function of DIR/gis_scheme_*.ci, an upper
bound. Reaching the placeholder with no such file is an error, never a count of 0."""
import glob
import os
import re
import sys

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
INDIRECT = "__indirect_call"
INDIRECT_TARGETS = "gis_scheme_*.ci"


def load(directory):
    frames, calls, dynamic, targets = {}, {}, set(), set()
    table_files = set(glob.glob(os.path.join(directory, INDIRECT_TARGETS)))
    for path in sorted(glob.glob(os.path.join(directory, "*.ci"))):
        with open(path) as fh:
            text = fh.read()
        for title, label in NODE.findall(text):
            m = re.search(r"\\n(\d+) bytes \(([^)]*)\)", label)
            if m:
                frames[title] = int(m.group(1))
                if "dynamic" in m.group(2):
                    dynamic.add(title)
                if path in table_files:
                    targets.add(title)
        for src, dst in EDGE.findall(text):
            calls.setdefault(src, set()).add(dst)
    if targets:
        calls[INDIRECT] = targets
        frames[INDIRECT] = 0
    return frames, calls, dynamic


def deepest(fn, frames, calls, stack=()):
    if fn in stack:
        raise RuntimeError("recursion: " + " -> ".join(stack + (fn,)))
    best, best_path = 0, ()
    for callee in sorted(calls.get(fn, ())):
        total, path = deepest(callee, frames, calls, stack + (fn,))
        if total > best:
            best, best_path = total, path
    return frames.get(fn, 0) + best, (fn,) + best_path


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    directory, root = argv[1], argv[2]
    limit = int(argv[argv.index("--limit") + 1]) if "--limit" in argv else None
    frames, calls, dynamic = load(directory)
    if root not in frames:
        print(f"stack_usage: {root} not found in {directory}/*.ci", file=sys.stderr)
        return 2
    try:
        total, path = deepest(root, frames, calls)
    except RuntimeError as exc:
        print(f"stack_usage: {exc}", file=sys.stderr)
        return 1
    reach, todo = set(), [root]
    while todo:
        f = todo.pop()
        if f not in reach:
            reach.add(f)
            todo.extend(calls.get(f, ()))
    if INDIRECT in reach and INDIRECT not in frames:
        print(f"stack_usage: {root} makes an indirect call and {directory} has no "
              f"{INDIRECT_TARGETS} to bound its targets", file=sys.stderr)
        return 1
    external = sorted(f for f in reach if f not in frames)
    print(f"worst stack of {root}: {total} bytes via " +
          " -> ".join(f"{f} ({frames.get(f, 0)})" for f in path))
    print("  outside the library, counted as 0: " + (", ".join(external) or "none"))
    if dynamic & reach:
        print("stack_usage: dynamic frames: " + ", ".join(sorted(dynamic & reach)), file=sys.stderr)
        return 1
    if limit is not None and total > limit:
        print(f"stack_usage: {total} bytes exceeds the limit of {limit}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
