#!/usr/bin/python3
"""The benchmarks' regression verdict, on the ours/peer ratio.

  bench_compare.py BASELINE CURRENT [--summary OUT.md] [--threshold T] [--fail-on-regression]
  bench_compare.py BASELINE_DIR CURRENT ...   (the baseline in the folder measured on CURRENT's device)
  bench_compare.py --which BASELINE_DIR CURRENT   (prints that baseline's path)
  bench_compare.py --make-baseline RUN.json [RUN.json ...] -o BASELINE

Files are `gesturecl bench --json` outputs (Google Benchmark's JSON with our counters and
context block). A case's figure is the median over its repetitions (and, for a baseline, over
the runs it was made from).

The verdict is on the ratio (our speed over the peer's, measured in the same run), which a
noisy shared machine moves far less than absolute times: a case is "slower" when its ratio fell
below the baseline's by more than its threshold, "faster" when it rose by more, else "same".
The threshold of a case is the larger of --threshold (default 0.25) and twice the spread of
its ratio that the baseline recorded (the largest |r / median - 1| over the runs it was made
from). Cases without a peer (no ratio) are listed with their device time only.
A case in the baseline but not in CURRENT is "missing"; a new case is "new". Files measured on
different devices or drivers are refused (exit 2): their ratios do not compare. Given a folder
(bench/baselines/), the script takes the one .json file in it made on CURRENT's device, platform
and driver, and refuses (exit 2, listing the devices it holds) when none or several were: CI
machines differ (the baselines hold an AVX-512 Xeon's and an AVX2 EPYC's), and each gets its own.

Exit status: 0, or 1 with --fail-on-regression when a case is slower or missing, 2 on bad input.
The absolute-time view is Google Benchmark's own tool: /usr/share/benchmark/compare.py
(libbenchmark-tools), e.g. `compare.py benchmarks BASELINE CURRENT`.
"""
import argparse
import json
import os
import statistics
import sys

IDENTITY_KEYS = ("gesturecl_device", "gesturecl_platform", "gesturecl_driver_version")
DEFAULT_THRESHOLD = 0.25
SPREAD_FACTOR = 2.0


class BadInput(Exception):
    pass


def load(path):
    try:
        with open(path) as f:
            data = json.load(f)
    except OSError as e:
        raise BadInput(f"{path}: cannot read ({e.strerror})")
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}: not JSON (line {e.lineno}: {e.msg})")
    if not isinstance(data, dict) or "context" not in data or "benchmarks" not in data:
        raise BadInput(f"{path}: not a Google Benchmark JSON file (no 'context' and 'benchmarks')")
    return data


def cases(data):
    """{case name: {"ratio": [...], "time_ms": [...], "spread": float or None}} per iteration run."""
    out = {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue  # aggregates (mean, median, stddev) are recomputed from the repetitions
        name = b.get("run_name", b["name"])
        c = out.setdefault(name, {"ratio": [], "time_ms": [], "peer_ms": [], "spread": b.get("ratio_spread")})
        unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
        c["time_ms"].append(b["real_time"] * unit)
        c.setdefault("cpu_ms", []).append(b.get("cpu_time", 0.0) * unit)
        if "ratio" in b:
            c["ratio"].append(b["ratio"])
        if "peer_ms" in b:
            c["peer_ms"].append(b["peer_ms"])
    return out


def median_or_none(values):
    return statistics.median(values) if values else None


def same_device(base, cur, base_path, cur_path):
    for key in IDENTITY_KEYS:
        a, b = base["context"].get(key), cur["context"].get(key)
        if a != b:
            raise BadInput(f"{cur_path} was measured on another device than {base_path}: {key} is "
                           f"'{b}', the baseline's '{a}'; ratios from different devices do not compare "
                           f"(make a baseline for this device with --make-baseline)")


def compare(base, cur, threshold):
    """Rows: (case, ours_ms, peer_ms-less ratio..., verdict)."""
    b_cases, c_cases = cases(base), cases(cur)
    rows = []
    for name in sorted(set(b_cases) | set(c_cases)):
        b, c = b_cases.get(name), c_cases.get(name)
        row = {"case": name, "verdict": "", "base_ratio": None, "ratio": None, "change": None,
               "time_ms": None, "base_time_ms": None, "time_change": None, "peer_ms": None,
               "threshold": None}
        if c is None:
            row["verdict"] = "missing"
            row["base_ratio"] = median_or_none(b["ratio"])
            row["base_time_ms"] = median_or_none(b["time_ms"])
            rows.append(row)
            continue
        row["time_ms"] = median_or_none(c["time_ms"])
        row["peer_ms"] = median_or_none(c["peer_ms"])
        row["ratio"] = median_or_none(c["ratio"])
        if b is None:
            row["verdict"] = "new"
            rows.append(row)
            continue
        row["base_time_ms"] = median_or_none(b["time_ms"])
        row["base_ratio"] = median_or_none(b["ratio"])
        if row["time_ms"] and row["base_time_ms"]:
            row["time_change"] = row["time_ms"] / row["base_time_ms"] - 1.0
        if row["ratio"] is None or row["base_ratio"] is None:
            row["verdict"] = "no peer"
            rows.append(row)
            continue
        t = max(threshold, SPREAD_FACTOR * (b["spread"] or 0.0))
        row["threshold"] = t
        row["change"] = row["ratio"] / row["base_ratio"] - 1.0
        row["verdict"] = "slower" if row["change"] < -t else "faster" if row["change"] > t else "same"
        rows.append(row)
    return rows


def fmt(value, pattern):
    return "" if value is None else pattern.format(value)


def summary_markdown(rows, base_path, cur_path, cur):
    ctx = cur["context"]
    lines = [f"### Benchmarks against `{base_path}`", "",
             f"Device: {ctx.get('gesturecl_device', '?')} ({ctx.get('gesturecl_platform', '?')}, driver "
             f"{ctx.get('gesturecl_driver_version', '?')}); commit {ctx.get('gesturecl_commit', '?')[:12]}; "
             f"timing: {ctx.get('timing', '?')}.", "",
             "| case | ours ms | peer ms | ratio | baseline ratio | ratio change | threshold | ours ms change | verdict |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        verdict = {"slower": "**slower**", "missing": "**missing**"}.get(r["verdict"], r["verdict"])
        lines.append(f"| `{r['case']}` | {fmt(r['time_ms'], '{:.3f}')} | {fmt(r['peer_ms'], '{:.3f}')} | "
                     f"{fmt(r['ratio'], '{:.3f}')} | {fmt(r['base_ratio'], '{:.3f}')} | "
                     f"{fmt(r['change'], '{:+.1%}')} | {fmt(r['threshold'], '{:.0%}')} | "
                     f"{fmt(r['time_change'], '{:+.1%}')} | {verdict} |")
    counts = {}
    for r in rows:
        counts[r["verdict"]] = counts.get(r["verdict"], 0) + 1
    lines += ["", "Verdicts: " + ", ".join(f"{v} {n}" for v, n in sorted(counts.items())) + ".", ""]
    return "\n".join(lines)


def make_baseline(paths, out):
    runs = [load(p) for p in paths]
    first = runs[0]
    for p, r in zip(paths[1:], runs[1:]):
        same_device(first, r, paths[0], p)
    per_case = {}
    for r in runs:
        for name, c in cases(r).items():
            e = per_case.setdefault(name, {"ratio": [], "time_ms": [], "peer_ms": []})
            if c["ratio"]:
                e["ratio"].append(statistics.median(c["ratio"]))
            if c["peer_ms"]:
                e["peer_ms"].append(statistics.median(c["peer_ms"]))
            e["time_ms"].append(statistics.median(c["time_ms"]))
            e.setdefault("cpu_ms", []).append(statistics.median(c["cpu_ms"]))
    benchmarks = []
    for name, e in sorted(per_case.items()):
        b = {"name": name, "run_name": name, "run_type": "iteration", "time_unit": "ms",
             "real_time": statistics.median(e["time_ms"]), "cpu_time": statistics.median(e["cpu_ms"]),
             "iterations": 1, "repetitions": 1, "threads": 1, "runs": len(e["time_ms"])}
        if e["peer_ms"]:
            b["peer_ms"] = statistics.median(e["peer_ms"])
        if e["ratio"]:
            med = statistics.median(e["ratio"])
            b["ratio"] = med
            b["ratio_spread"] = max(abs(x / med - 1.0) for x in e["ratio"]) if med else 0.0
        benchmarks.append(b)
    baseline = {"context": dict(first["context"], baseline_runs=len(runs)), "benchmarks": benchmarks}
    with open(out + ".tmp", "w") as f:
        json.dump(baseline, f, indent=1)
        f.write("\n")
    import os
    os.replace(out + ".tmp", out)
    print(f"bench_compare: baseline of {len(runs)} runs, {len(benchmarks)} cases, written to {out}")


def baseline_for(folder, cur, cur_path):
    """The path of the one baseline in folder made on cur's device (IDENTITY_KEYS)."""
    try:
        names = sorted(n for n in os.listdir(folder) if n.endswith(".json"))
    except OSError as e:
        raise BadInput(f"{folder}: cannot list ({e.strerror})")
    want = tuple(cur["context"].get(k) for k in IDENTITY_KEYS)
    matches, seen = [], []
    for name in names:
        path = os.path.join(folder, name)
        ctx = load(path)["context"]
        ident = tuple(ctx.get(k) for k in IDENTITY_KEYS)
        seen.append(f"{name}: '{ident[0]}'")
        if ident == want:
            matches.append(path)
    if len(matches) != 1:
        held = "; ".join(seen) if seen else "no .json files"
        what = "no baseline" if not matches else f"{len(matches)} baselines ({', '.join(matches)})"
        raise BadInput(f"{folder} holds {what} made on the device of {cur_path} ('{want[0]}', "
                       f"driver '{want[2]}'); it holds {held} "
                       f"(make a baseline for this device with --make-baseline)")
    return matches[0]


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--make-baseline", action="store_true", help="make a baseline from the runs given")
    ap.add_argument("--which", action="store_true",
                    help="print the path of the baseline in BASELINE_DIR made on CURRENT's device")
    ap.add_argument("-o", "--output", help="the baseline to write (with --make-baseline)")
    ap.add_argument("--summary", help="write the Markdown summary to this file")
    ap.add_argument("--threshold", type=float, default=DEFAULT_THRESHOLD,
                    help=f"the least relative ratio change that counts (default {DEFAULT_THRESHOLD})")
    ap.add_argument("--fail-on-regression", action="store_true",
                    help="exit 1 when a case is slower or missing")
    args = ap.parse_args(argv)
    try:
        if args.make_baseline:
            if not args.output:
                raise BadInput("--make-baseline needs -o BASELINE")
            make_baseline(args.files, args.output)
            return 0
        if len(args.files) != 2:
            raise BadInput("give BASELINE and CURRENT")
        base_path, cur_path = args.files
        if args.which:
            if not os.path.isdir(base_path):
                raise BadInput(f"--which needs a folder of baselines, not {base_path}")
            print(baseline_for(base_path, load(cur_path), cur_path))
            return 0
        if os.path.isdir(base_path):
            cur = load(cur_path)
            base_path = baseline_for(base_path, cur, cur_path)
            base = load(base_path)
        else:
            base, cur = load(base_path), load(cur_path)
        same_device(base, cur, base_path, cur_path)
        rows = compare(base, cur, args.threshold)
    except BadInput as e:
        print(f"bench_compare: error: {e}", file=sys.stderr)
        return 2
    text = summary_markdown(rows, base_path, cur_path, cur)
    print(text)
    if args.summary:
        with open(args.summary, "w") as f:
            f.write(text)
    bad = [r for r in rows if r["verdict"] in ("slower", "missing")]
    return 1 if bad and args.fail_on_regression else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
