#!/usr/bin/python3
"""The table of scripts/ablations.sh: per run, the median over the seeds of each measure of
`gesturecl eval --json` (the output view at 100 fps, whole held-out takes through generate's
path; the window view for eq. 4) and of the adversarial stage's balance (metrics.jsonl).

    ablations_table.py OUT NSEEDS SEED... RUN...

reads OUT/RUN_seedSEED/eval.json and metrics.jsonl and prints a Markdown table; a cell is
"median (min-max)" over the seeds where there are several.
"""
import json
import statistics
import sys


def adversarial_balance(path):
    """The MSE over the adversarial stage (mean of the last 10 % of its objective steps over the
    mean of the first 5 %) and the highest mean accuracy (real and generated averaged) of any
    discriminator over the last 10 % of the steps; None for a run without that stage."""
    lines = [json.loads(l) for l in open(path) if l.strip()]
    adv = [l for l in lines if l.get("stage") == "adversarial"]
    if not adv:
        return None, None
    mse = [l["mse"] for l in adv if "mse" in l]
    head = mse[:max(1, len(mse) // 20)]
    tail = mse[-max(1, len(mse) // 10):]
    last = adv[-max(1, len(adv) // 10):]
    best = 0.0
    for name in ("phase", "motion", "minibatch", "displacement"):
        acc = [0.5 * (l[name]["acc_real"] + l[name]["acc_fake"]) for l in last if name in l]
        if acc:
            best = max(best, sum(acc) / len(acc))
    return statistics.mean(tail) / statistics.mean(head), best


def measures(run_dir):
    r = json.load(open(f"{run_dir}/eval.json"))
    o = r["output"]
    k = o["at_100fps"]
    ratio = lambda d: d["generated"] / d["real"] if d["real"] else float("nan")
    mse_rise, disc = adversarial_balance(f"{run_dir}/metrics.jsonl")
    return {
        "wrist speed, generated / real": ratio(k["wrist_speed_cm_s"]),
        "wrist jerk, generated / real": ratio(k["wrist_jerk_cm_s3"]),
        "window jump eq. 4, generated / real": ratio(r["motion"]["window_jump_cm2"]),
        "wrist speed Hellinger": k["wrist_speed_cm_s"]["hellinger"],
        "wrist acceleration Hellinger": k["wrist_acceleration_cm_s2"]["hellinger"],
        "spread ratio, arms": k["spread_ratio_arms"],
        "100 fps / 20 fps wrist speed": o["speed_ratio_100_to_20"],
        "20 Hz line (1: none)": o["line_20hz"]["generated"],
        "GENEA average jerk, generated / real": ratio(k["genea"]["jerk_cm_s3"]),
        "GENEA average acceleration, generated / real": ratio(k["genea"]["acceleration_cm_s2"]),
        "GENEA speed Hellinger (all joints)": k["genea"]["speed_hellinger"],
        "beat consistency (real: %.3f)" % o["beats"]["beat_consistency"]["real"]: o["beats"]["beat_consistency"]["generated"],
        "stroke onsets on prosodic peaks (real: %.3f)" % o["beats"]["stroke_onsets_on_peaks"]["real"]:
            o["beats"]["stroke_onsets_on_peaks"]["generated"],
        "phases vs annotation, weighted F1 (real: %.3f)" % o["phases_vs_annotation"]["weighted_f1"]["real"]:
            o["phases_vs_annotation"]["weighted_f1"]["generated"],
        "MSE, end / start of adversarial training": mse_rise,
        "highest discriminator accuracy, last 10 %": disc,
    }


def cell(values):
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    m = statistics.median(values)
    if len(values) == 1:
        return "%.3g" % m
    return "%.3g (%.3g-%.3g)" % (m, min(values), max(values))


def main():
    out, n = sys.argv[1], int(sys.argv[2])
    seeds, runs = sys.argv[3:3 + n], sys.argv[3 + n:]
    table = {run: [measures(f"{out}/{run}_seed{s}") for s in seeds] for run in runs}
    # Row names carry the real figure of the first run's first seed (the same held-out takes).
    names = list(table[runs[0]][0].keys())
    print("| measure (median of %d seeds, range) | " % n + " | ".join(runs) + " |")
    print("|---|" + "---|" * len(runs))
    for i, name in enumerate(names):
        cells = []
        for run in runs:
            cells.append(cell([list(m.values())[i] for m in table[run]]))
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
