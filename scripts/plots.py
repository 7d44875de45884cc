"""The pictures of gesturecl, drawn with matplotlib (Debian's python3-matplotlib; run with
/usr/bin/python3). `gesturecl eval --plots DIR` and scripts/ablations.sh call it.

usage:
  plots.py curves RUN_DIR OUT.png
      the training curves of a run from its metrics.jsonl: per stage its losses and
      accuracies over the steps (the classifier's cross-entropy and validation F1, the MSE of
      pretraining, the discriminators' accuracies on real and generated windows with the
      history snapshot of phase pretraining, and per discriminator in adversarial training)
  plots.py histograms EVAL.json OUT.png
      the wrist speed and acceleration histograms of real and generated motion from a report
      of `gesturecl eval --json`, with their Hellinger distances
  plots.py fig1 REAL.safetensors OUT.png NAME=GENERATED.csv [NAME=GENERATED.csv ...]
      the paper's Fig. 1: the distribution of the 16 arm joints' positions over a clip, front
      (x, y) and side (z, y) projections, at 4 fps, for the real motion (a take of a prepared
      cache: CACHE/takes/NAME.safetensors, 100 fps) and each generated motion (CSV of
      `gesturecl generate`, any frame rate dividing into 4 fps), one column of panels each
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402

ADVERSARIES = ["phase", "motion", "minibatch", "displacement"]
ARM_JOINTS = list(range(5, 21))  # config/model_skeleton.hpp: the last 16 of the 21 joints


def _lines(run_dir):
    out = {}
    with open(os.path.join(run_dir, "metrics.jsonl")) as f:
        for line in f:
            try:
                j = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut by a kill
            if "step" in j and not j.get("summary"):
                out.setdefault(j["stage"], []).append(j)
    return out


def _smooth(v, n=25):
    v = np.asarray(v, dtype=float)
    if len(v) < n:
        return v
    return np.convolve(v, np.ones(n) / n, mode="valid")


def curves(run_dir, out):
    stages = _lines(run_dir)
    order = [s for s in ["classifier", "pretrain", "phase_pretrain", "motion_pretrain", "adversarial"] if s in stages]
    if not order:
        raise SystemExit(f"{run_dir}/metrics.jsonl: no training steps")
    fig, axes = plt.subplots(len(order), 1, figsize=(9, 2.6 * len(order)), squeeze=False)
    for ax, stage in zip(axes[:, 0], order):
        lines = stages[stage]
        steps = [j["step"] for j in lines]
        ax.set_title(stage)
        ax.set_xlabel("step")
        if stage == "classifier":
            ax.plot(steps, [j["loss"] for j in lines], lw=0.6, label="cross-entropy")
            v = [(j["step"], j["validation_weighted_f1"]) for j in lines if "validation_weighted_f1" in j]
            if v:
                ax.plot(*zip(*v), "o-", label="validation weighted F1")
        elif stage == "pretrain":
            ax.plot(steps, [j["mse"] for j in lines], lw=0.6, label="MSE")
        elif stage in ("phase_pretrain", "motion_pretrain"):
            for key in ("acc_real", "acc_fake"):
                s = _smooth([j[key] for j in lines])
                ax.plot(steps[len(steps) - len(s):], s, label=key.replace("acc_fake", "accuracy on generated")
                        .replace("acc_real", "accuracy on real"))
            if stage == "phase_pretrain":
                h = [j["history"] for j in lines]
                ax2 = ax.twinx()
                ax2.step(steps, h, color="grey", lw=0.8, where="post")
                ax2.set_ylabel("history snapshot")
            ax.set_ylim(-0.05, 1.05)
        else:
            for name in ADVERSARIES:
                if name not in lines[0]:
                    continue
                s = _smooth([(j[name]["acc_real"] + j[name]["acc_fake"]) / 2 for j in lines])
                ax.plot(steps[len(steps) - len(s):], s, label=f"{name} accuracy")
            ax.set_ylim(-0.05, 1.05)
            ax2 = ax.twinx()
            ax2.plot(steps, [j["generator_loss"] for j in lines], color="black", lw=0.4, alpha=0.5)
            ax2.set_ylabel("eq. 3 loss")
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"plots: training curves -> {out}")


def histograms(eval_json, out):
    r = json.load(open(eval_json))
    m = r["motion"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    for ax, key, title in [(axes[0], "wrist_speed_cm_s", "wrist speed (cm/s)"),
                           (axes[1], "wrist_acceleration_cm_s2", "wrist acceleration (cm/s²)")]:
        h = m[key]
        edges = np.linspace(0, h["top"], h["bins"] + 1)
        centres = (edges[:-1] + edges[1:]) / 2
        width = edges[1] - edges[0]
        ax.bar(centres, h["real"], width=width, alpha=0.5, label="real")
        ax.bar(centres, h["generated"], width=width, alpha=0.5, label="generated")
        ax.set_title(f"{title}: Hellinger {h['hellinger']:.3f}")
        ax.set_ylabel("share of frames")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"plots: velocity histograms -> {out}")


def _generated(path):
    rows = list(csv.reader(line for line in open(path) if not line.startswith("#")))
    t = np.array([float(r[1]) for r in rows[1:]])
    x = np.array([[float(v) for v in r[2:]] for r in rows[1:]], dtype=float)
    fps = round(1.0 / (t[1] - t[0])) if len(t) > 1 else 20
    return x.reshape(len(x), 21, 3), fps


def fig1(real_path, out, runs):
    real = safetensors_io.load(real_path)["motion"].numpy().reshape(-1, 21, 3)
    panels = [("real", real[::25])]  # 100 fps -> 4 fps
    for spec in runs:
        name, path = spec.split("=", 1)
        g, fps = _generated(path)
        panels.append((name, g[::max(1, fps // 4)]))
    frames = min(len(p) for _, p in panels)
    fig, axes = plt.subplots(2, len(panels), figsize=(2.4 * len(panels), 5.2), squeeze=False)
    for col, (name, p) in enumerate(panels):
        arms = p[:frames, ARM_JOINTS, :]
        for row, (a, b, label) in enumerate([(0, 1, "front (x, y)"), (2, 1, "side (z, y)")]):
            ax = axes[row, col]
            ax.scatter(arms[:, :, a].ravel(), arms[:, :, b].ravel(), s=1, alpha=0.3)
            ax.set_aspect("equal")
            ax.set_xlim(-80, 80)
            ax.set_ylim(-40, 80)
            ax.set_xticks([])
            ax.set_yticks([])
            if row == 0:
                ax.set_title(name, fontsize=9)
            if col == 0:
                ax.set_ylabel(label, fontsize=8)
    fig.suptitle(f"arm joint positions over {frames / 4:.0f} s at 4 fps (cm)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"plots: Fig. 1 panels -> {out}")


def main():
    if len(sys.argv) < 4 or sys.argv[1] not in ("curves", "histograms", "fig1"):
        print(__doc__, file=sys.stderr)
        return 2
    if sys.argv[1] == "curves":
        curves(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "histograms":
        histograms(sys.argv[2], sys.argv[3])
    else:
        fig1(sys.argv[2], sys.argv[3], sys.argv[4:])
    return 0


if __name__ == "__main__":
    sys.exit(main())
