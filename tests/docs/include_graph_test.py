"""The rooms' include graph points down DESIGN's table, never back up.

    include_graph_test.py SOURCE_DIR

Each room (a top-level folder of sources) may include only the rooms listed for it below, and
data and nn never include each other. A file's own room is always allowed. Prints every include
that breaks the order (file:line, the include, the room it reaches) and exits 1 if any does.
"""
import os
import re
import sys

src = sys.argv[1]
# The order of docs/developing.md's "Layout" (and DESIGN.md): a room may use the rooms below it.
allowed = {
    "backend": set(),
    "io": set(),
    "config": {"io"},
    "data": {"config", "io"},
    "nn": {"backend", "config", "io"},
    "conformance": {"nn", "backend", "config", "io"},
    "tune": {"conformance", "nn", "backend", "config", "io"},
    "train": {"nn", "data", "backend", "config", "io"},
    "eval": {"train", "nn", "data", "backend", "config", "io"},
    "app": {"eval", "train", "tune", "conformance", "nn", "data", "backend", "config", "io"},
    "bench": None,   # everything
    "tests": None,
    "fuzz": None,
}
problems = []
files = 0
for room, may in allowed.items():
    top = os.path.join(src, room)
    if may is None or not os.path.isdir(top):
        continue
    for base, _, names in os.walk(top):
        for name in names:
            if not name.endswith((".cpp", ".hpp")):
                continue
            path = os.path.join(base, name)
            files += 1
            for n, line in enumerate(open(path, errors="replace"), 1):
                m = re.match(r'\s*#\s*include\s+"([a-z_]+)/', line)
                if not m:
                    continue
                target = m.group(1)
                if target == room or target not in allowed:
                    continue
                if target not in may:
                    problems.append("%s:%d: %s includes %s (%s may use: %s)" % (
                        os.path.relpath(path, src), n, room, line.strip().split()[-1], room,
                        ", ".join(sorted(may)) or "nothing of ours"))
for p in problems:
    print("FAIL: " + p)
print("include_graph_test: %d files, %d includes against the order" % (files, len(problems)))
sys.exit(1 if problems else 0)
