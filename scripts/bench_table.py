"""Turns the console output of `gesturecl bench` into the Markdown rows of the README's table.

usage: build/gesturecl bench | python3 scripts/bench_table.py
"""
import re
import sys


def main():
    print("| case | device time | ours | peer | ours / peer | launches per call | wall ms per call |")
    print("|---|---|---|---|---|---|---|")
    for line in sys.stdin:
        m = re.match(r"^(\S+?)(?:/min_time:\S+|/iterations:\d+)?/manual_time\s+([\d.]+) (\w+)\s", line)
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
