#!/usr/bin/python3
"""Draws the frames of `gesturecl render` and encodes them with the speech (ffmpeg).

    render.py SPEC.json

SPEC (written by app/render_command.cpp): frames, fps, width, height, names (one per motion),
bones ([parent, child] model joints; -1 the root at the origin), raw (a float32 file of
(frames, motions, 21, 3) positions in cm, y up), audio (a path or null), output (the MP4 to
write), probe (a time in seconds or null) and probe_out (where to write what it finds). Each motion is drawn as the model skeleton seen
from the front (x right, y up), side by side, in its own colour, with a line at the hips'
height, its name and the time; the frames go to ffmpeg as raw RGB (H.264, yuv420p, the audio as AAC). With
probe, the pixel position of every joint of every motion in the frame at that time is written
to probe_out (the render test reads it back from the video). A progress line on stderr
about once a second, unless quiet (true for gesturecl --quiet).
"""
import json
import subprocess
import sys
import time

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = ["#1f5fd6", "#d62020", "#1a9641", "#8e44ad", "#e67e22", "#16a085"]


def main():
    spec = json.load(open(sys.argv[1]))
    frames, fps, width, height = spec["frames"], spec["fps"], spec["width"], spec["height"]
    names, bones = spec["names"], spec["bones"]
    m = len(names)
    p = np.fromfile(spec["raw"], dtype="<f4").reshape(frames, m, 21, 3)
    # Side by side: each motion shifted right by a fixed spacing; one scale for all.
    spacing = 90.0
    shift = np.array([(i - (m - 1) / 2) * spacing for i in range(m)])
    xs = p[:, :, :, 0] + shift[None, :, None]
    ys = p[:, :, :, 1]
    # The skeletons fill the height: from below the lowest joint to above the highest (names).
    lo_y, hi_y = float(ys.min()) - 15, float(ys.max()) + 30
    half_w = max((hi_y - lo_y) * width / height / 2, float(np.abs(xs).max()) + 20)
    dpi = 100
    fig = plt.figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(-half_w, half_w)
    ax.set_ylim(lo_y, lo_y + 2 * half_w * height / width)
    ax.set_axis_off()
    fig.patch.set_facecolor("white")
    ax.plot([-half_w, half_w], [0, 0], color="#dddddd", lw=1)  # the hips' height (the locked root)
    for i in range(m):
        ax.text(shift[i], lo_y + 2 * half_w * height / width - 12, names[i], ha="center", va="top",
                color=COLOURS[i % len(COLOURS)], fontsize=14)
    clock = ax.text(-half_w + 5, lo_y + 5, "", fontsize=12, color="#444444")
    lines = []
    for i in range(m):
        c = COLOURS[i % len(COLOURS)]
        lines.append([ax.plot([], [], color=c, lw=4, solid_capstyle="round")[0] for _ in bones])
    dots = [ax.plot([], [], "o", color=COLOURS[i % len(COLOURS)], ms=6)[0] for i in range(m)]

    cmd = ["ffmpeg", "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
           "-s", "%dx%d" % (width, height), "-r", str(fps), "-i", "-"]
    if spec["audio"]:
        cmd += ["-i", spec["audio"], "-c:a", "aac", "-b:a", "128k", "-shortest"]
    cmd += ["-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "18", "-movflags", "+faststart", "-f", "mp4", spec["output"]]
    enc = subprocess.Popen(cmd, stdin=subprocess.PIPE)
    probe_frame = None if spec["probe"] is None else int(round(spec["probe"] * fps))
    quiet = bool(spec.get("quiet", False))
    last = time.time()
    for f in range(frames):
        for i in range(m):
            for k, (a, b) in enumerate(bones):
                ax_, ay_ = (shift[i], 0.0) if a < 0 else (xs[f, i, a], ys[f, i, a])
                lines[i][k].set_data([ax_, xs[f, i, b]], [ay_, ys[f, i, b]])
            dots[i].set_data(xs[f, i], ys[f, i])
        clock.set_text("%.2f s" % (f / fps))
        fig.canvas.draw()
        rgb = np.asarray(fig.canvas.buffer_rgba())[:, :, :3]
        enc.stdin.write(np.ascontiguousarray(rgb).tobytes())
        if f == probe_frame:
            px = ax.transData.transform(np.stack([xs[f].reshape(-1), ys[f].reshape(-1)], axis=1))
            json.dump({"frame": f, "time": f / fps, "width": width, "height": height,
                       "colours": [COLOURS[i % len(COLOURS)] for i in range(m)],
                       # (motions, 21, [column, row]), rows counted from the top as in an image
                       "pixels": [[[float(x), float(height - y)] for x, y in px[i * 21:(i + 1) * 21]]
                                  for i in range(m)]},
                      open(spec["probe_out"], "w"))
        if not quiet and (time.time() - last >= 1.0 or f == frames - 1):
            last = time.time()
            sys.stderr.write("\rrender: frame %d/%d (%d %%)" % (f + 1, frames, 100 * (f + 1) // frames))
            sys.stderr.flush()
    if not quiet:
        sys.stderr.write("\n")
    enc.stdin.close()
    if enc.wait() != 0:
        sys.exit("render: ffmpeg failed (exit %d)" % enc.returncode)


if __name__ == "__main__":
    main()
