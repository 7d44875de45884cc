#!/usr/bin/env bash
# `gesturecl render` end to end: a generated motion (a model made by `init` on a prepared
# synthetic take, as CSV) beside the take's own motion capture, with its speech, into an MP4.
# ffprobe must report the take's duration, 1280x720, the requested 25 fps and an audio stream;
# the frame at a known time, decoded from the video, must show each motion's colour at every
# joint where the motion puts it (the script's probe gives the pixel of each joint) and
# background 200 px away; a rate above the motion's is refused and leaves no file.
#   tests/view/render_test.sh path/to/gesturecl
set -euo pipefail
exe=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v ffmpeg >/dev/null || { echo "SKIP: ffmpeg is not installed (scripts/install-deps.sh installs it)"; exit 0; }
command -v espeak-ng >/dev/null || { echo "SKIP: espeak-ng is not installed"; exit 0; }
/usr/bin/python3 -c "import matplotlib" 2>/dev/null || { echo "SKIP: python3-matplotlib is not installed"; exit 0; }

"$exe" synth -o "$dir/corpus" --minutes 0.2 --take-seconds 12 --seed 4 > /dev/null
"$exe" prepare "$dir/corpus" -o "$dir/cache" -c "$src/tests/train/tiny_networks.toml" > /dev/null
"$exe" init -o "$dir/model.safetensors" -c "$src/tests/train/tiny_networks.toml" --dataset "$dir/cache" > /dev/null
take="$dir/corpus/synth_001"
"$exe" generate "$dir/model.safetensors" "$take.wav" -o "$dir/g.csv" > /dev/null
t=6.4
"$exe" render "$dir/g.csv" "$take.bvh" --audio "$take.wav" --fps 25 --joint-map synthetic --probe $t \
  -o "$dir/out.mp4" > "$dir/render.log" 2>&1 || { cat "$dir/render.log"; fail "render"; }
grep -q "render: frame 300/300 (100 %)" "$dir/render.log" || { cat "$dir/render.log"; fail "the progress line"; }
ls "$dir" | grep -q partial && fail "a partial file was left"
ffprobe -v error -show_entries stream=codec_type,codec_name,width,height,r_frame_rate:format=duration -of json \
  "$dir/out.mp4" > "$dir/probe.json"
ffmpeg -v error -ss $t -i "$dir/out.mp4" -frames:v 1 -f rawvideo -pix_fmt rgb24 "$dir/frame.rgb"
/usr/bin/python3 - "$dir" <<'PY' || fail "the video is not the motion"
import json, sys
d = sys.argv[1]
p = json.load(open(d + "/probe.json"))
video = [s for s in p["streams"] if s["codec_type"] == "video"]
audio = [s for s in p["streams"] if s["codec_type"] == "audio"]
assert len(video) == 1 and len(audio) == 1, p["streams"]
v = video[0]
assert (v["codec_name"], v["width"], v["height"], v["r_frame_rate"]) == ("h264", 1280, 720, "25/1"), v
assert abs(float(p["format"]["duration"]) - 12.0) < 0.1, p["format"]
probe = json.load(open(d + "/out.mp4.probe.json"))
assert probe["frame"] == 160, probe["frame"]
rgb = open(d + "/frame.rgb", "rb").read()
assert len(rgb) == 1280 * 720 * 3
def pixel(x, y):
    i = (y * 1280 + x) * 3
    return rgb[i], rgb[i + 1], rgb[i + 2]
def near(x, y, colour, r=4):
    want = tuple(int(colour[k:k + 2], 16) for k in (1, 3, 5))
    for yy in range(int(y) - r, int(y) + r + 1):
        for xx in range(int(x) - r, int(x) + r + 1):
            if 0 <= xx < 1280 and 0 <= yy < 720 and sum(abs(a - b) for a, b in zip(pixel(xx, yy), want)) < 90:
                return True
    return False
for m, (joints, colour) in enumerate(zip(probe["pixels"], probe["colours"])):
    for j, (x, y) in enumerate(joints):
        assert near(x, y, colour), "motion %d joint %d: no %s pixel at (%.0f, %.0f)" % (m, j, colour, x, y)
    wx, wy = joints[7]
    assert all(c > 200 for c in pixel(int(wx), int(wy) + 200 if wy < 500 else int(wy) - 200)), "not background 200 px away"
print("render_test: 2 motions x 21 joints drawn where the files put them at frame 160; 12 s, 1280x720, 25 fps, audio")
PY
if "$exe" render "$dir/g.csv" --fps 200 -o "$dir/fast.mp4" > "$dir/fast.log" 2>&1; then fail "--fps above the motion's rate"; fi
grep -q "above the motions' lowest rate" "$dir/fast.log" || { cat "$dir/fast.log"; fail "the refusal"; }
[[ ! -e $dir/fast.mp4 ]] || fail "the refused render left a file"
echo "render_test: all checks passed"
