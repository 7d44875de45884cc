"""The documentation covers the command line as it is, and its links lead somewhere.

    docs_test.py GESTURECL SOURCE_DIR

- every subcommand that `gesturecl --help` lists has its row in docs/commands.md and its line
  in the README's command table;
- every flag that `gesturecl SUB --help` lists is in that row, and every flag the row's
  synopsis names exists (stale docs fail too); the global options are in the global table;
- every GESTURECL_* variable the sources read is in docs/commands.md's environment table;
- every relative link in README.md and docs/*.md names a file that exists, and an anchor a
  heading of it.
Exits 1 with one line per finding.
"""
import glob
import os
import re
import subprocess
import sys

exe, src = sys.argv[1], sys.argv[2]
problems = []


def run_help(*args):
    out = subprocess.run([exe, *args, "--help"], capture_output=True, text=True)
    if out.returncode != 0:
        problems.append("gesturecl %s --help exited %d" % (" ".join(args), out.returncode))
    return out.stdout


def section(text, title):
    """The lines of a CLI11 help section ("Options:", "Subcommands:")."""
    lines, on = [], False
    for line in text.splitlines():
        if line.strip() == title:
            on = True
            continue
        if on and line and not line.startswith(" "):
            break
        if on:
            lines.append(line)
    return lines


def option_names(help_text):
    """{long name: short name or None} of a help text's options (--help left out)."""
    flags = {}
    for line in section(help_text, "Options:"):
        m = re.match(r"^  (\S+)", line)
        if not m:
            continue
        names = [re.sub(r"\{.*$", "", n) for n in m.group(1).split(",")]
        longs = [n for n in names if n.startswith("--") and n != "--help"]
        shorts = [n for n in names if re.match(r"^-[a-zA-Z]$", n)]
        for n in longs:
            flags[n] = shorts[0] if shorts else None
    return flags


def long_flags(help_text):
    return set(option_names(help_text))


commands_md = open(os.path.join(src, "docs", "commands.md")).read()
readme = open(os.path.join(src, "README.md")).read()
root = run_help()
subcommands = [re.match(r"^  (\S+)", l).group(1) for l in section(root, "Subcommands:") if re.match(r"^  \S", l)]
if len(subcommands) < 10:
    problems.append("gesturecl --help lists only %d subcommands: %s" % (len(subcommands), subcommands))

rows = {}
for line in commands_md.splitlines():
    m = re.match(r"^\| `gesturecl ([a-z]+)[ `]", line)
    if m:
        rows.setdefault(m.group(1), line)
for sub in subcommands:
    row = rows.get(sub)
    if row is None:
        problems.append("docs/commands.md has no row for 'gesturecl %s'" % sub)
        continue
    if not re.search(r"^\| `gesturecl %s` \|" % sub, readme, re.M):
        problems.append("the README's command table has no line for 'gesturecl %s'" % sub)
    names = option_names(run_help(sub))
    flags = set(names)
    for f in sorted(flags):
        short = names[f]
        documented = re.search(re.escape(f) + r"(?![a-z-])", row) or (
            short and re.search(r"`[^`]*" + re.escape(short) + r"(?![a-zA-Z-])", row))
        if not documented:
            problems.append("docs/commands.md's row for '%s' does not document %s" % (sub, f))
    synopsis = row.split("|")[1]
    for f in sorted(set(re.findall(r"--[a-z][a-z-]*", synopsis))):
        if f not in flags:
            problems.append("docs/commands.md's synopsis of '%s' names %s, which gesturecl %s --help does not list"
                            % (sub, f, sub))

for f in sorted(long_flags(root) - {"--version"}):
    if not re.search(r"^\| `%s" % re.escape(f), commands_md, re.M):
        problems.append("docs/commands.md's global options have no row for %s" % f)

used = set()
for path in glob.glob(os.path.join(src, "*", "**", "*.[ch]pp"), recursive=True):
    top = os.path.relpath(path, src).split(os.sep)[0]
    if top in ("build", "tests", "fuzz"):  # test hooks are documented where the tests are
        continue
    used |= set(re.findall(r'getenv\("(GESTURECL_[A-Z0-9_]+)"\)', open(path, errors="replace").read()))
for var in sorted(used):
    if not re.search(r"^\| `%s" % var, commands_md, re.M):
        problems.append("docs/commands.md's environment table has no row for %s (read by the sources)" % var)


def anchors(path):
    out = set()
    for line in open(path):
        m = re.match(r"^#+ (.*)", line)
        if m:
            out.add(re.sub(r"[^\w\- ]", "", m.group(1).strip().lower()).replace(" ", "-"))
    return out


for doc in [os.path.join(src, "README.md")] + glob.glob(os.path.join(src, "docs", "*.md")):
    for m in re.finditer(r"\]\(([^)#\s]+)(#[^)\s]*)?\)", open(doc).read()):
        target, anchor = m.group(1), m.group(2)
        if target.startswith("http"):
            continue
        path = os.path.normpath(os.path.join(os.path.dirname(doc), target))
        if not os.path.exists(path):
            problems.append("%s links to %s, which does not exist" % (os.path.relpath(doc, src), target))
        elif anchor and path.endswith(".md") and anchor[1:] not in anchors(path):
            problems.append("%s links to %s%s: no such heading" % (os.path.relpath(doc, src), target, anchor))

for p in problems:
    print("FAIL: " + p)
print("docs_test: %d subcommands, %d problems" % (len(subcommands), len(problems)))
sys.exit(1 if problems else 0)
