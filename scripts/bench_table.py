"""Turns the console output of `gesturecl bench` into the Markdown rows of the tables in docs/benchmarks.md and docs/performance-log.md.

usage: build/gesturecl bench | python3 scripts/bench_table.py
       python3 scripts/bench_table.py --spread run1.txt run2.txt ...   (the spread table: per case,
       the median and range of the device time and of ours / peer over the saved runs)
"""
import re
import statistics
import sys

LINE = re.compile(r"^(\S+?)(?:/min_time:\S+|/iterations:\d+)?/manual_time\s+([\d.]+) (\w+)\s")
TO_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def fmt(v):
    return f"{v:.3g}" if v < 1000 else f"{v:,.0f}"


def spread(paths):
    cases = {}
    for path in paths:
        with open(path) as f:
            for line in f:
                m = LINE.match(line)
                if not m:
                    continue
                name, time, unit = m.groups()
                counters = dict(re.findall(r"(\S+?)=(\S+)", line))
                c = cases.setdefault(name, {"ms": [], "ratio": []})
                c["ms"].append(float(time) * TO_MS[unit])
                if "ratio" in counters:
                    c["ratio"].append(float(counters["ratio"]))
    print("| case | device time, median (range) | ours / peer, median (range) | runs |")
    print("|---|---|---|---|")
    for name, c in cases.items():
        ms, r = c["ms"], c["ratio"]
        ratio = f"{statistics.median(r):.2f} ({min(r):.2f}-{max(r):.2f})" if r else "-"
        print(f"| {name} | {fmt(statistics.median(ms))} ms ({fmt(min(ms))}-{fmt(max(ms))}) | {ratio} | {len(ms)} |")


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--spread":
        spread(sys.argv[2:])
        return
    print("| case | device time | ours | peer | ours / peer | launches per call | wall ms per call |")
    print("|---|---|---|---|---|---|---|")
    for line in sys.stdin:
        m = LINE.match(line)
        if not m:
            continue
        name, time, unit = m.groups()
        counters = dict(re.findall(r"(\S+?)=(\S+)", line))
        ours = counters.get("GFLOP/s")
        if ours:
            ours = f"{float(ours):.1f} GFLOP/s"
        elif name.endswith("/n:1"):
            ours = "(one float: the launch floor)"
        else:
            ours = f"{float(counters.get('GB/s', 'nan')):.1f} GB/s"
        peer = counters.get("peer_GFLOP/s")
        peer = f"{float(peer):.1f} GFLOP/s" if peer else "-"
        ratio = counters.get("ratio")
        ratio = f"{float(ratio):.2f}" if ratio else "-"
        wall = float(counters.get("wall_ms", "nan"))
        print(f"| {name} | {time} {unit} | {ours} | {peer} | {ratio} | {counters.get('launches', '-')} | {wall:.3g} |")


if __name__ == "__main__":
    main()
