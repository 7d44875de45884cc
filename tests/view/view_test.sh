#!/usr/bin/env bash
# `gesturecl view` in a real browser: a generated motion (from a model made by `init` on a
# prepared synthetic take) beside the take's own motion capture, with its speech and phases,
# opened in headless Chromium. The page seeks to a time through its hook (?seek=T) and reports
# the joint positions it draws: those of the generated motion must equal the same motion's CSV
# (written by `generate`) at that frame, and the phase label shown must be the take's label at
# that time. A screenshot at that time must show both skeletons, the generated one (blue) left
# of the motion capture (red). A second page plays the same motion from generate's CSV, JSON and
# NPY files: each must be drawn where the CSV puts the joints.
#   tests/view/view_test.sh path/to/gesturecl
set -euo pipefail
exe=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v chromium >/dev/null || { echo "SKIP: chromium is not installed (scripts/install-deps.sh installs it)"; exit 0; }
command -v espeak-ng >/dev/null || { echo "SKIP: espeak-ng is not installed"; exit 0; }
[[ -e /usr/share/javascript/three/three.min.js ]] || { echo "SKIP: three.js is missing (Debian libjs-three)"; exit 0; }

"$exe" synth -o "$dir/corpus" --minutes 0.2 --take-seconds 12 --seed 4 > /dev/null
"$exe" prepare "$dir/corpus" -o "$dir/cache" -c "$src/tests/train/tiny_networks.toml" > /dev/null
"$exe" init -o "$dir/model.safetensors" -c "$src/tests/train/tiny_networks.toml" --dataset "$dir/cache" > /dev/null
take="$dir/corpus/synth_001"
"$exe" generate "$dir/model.safetensors" "$take.wav" -o "$dir/g.bvh" --format points-bvh > /dev/null  # joints as written
"$exe" generate "$dir/model.safetensors" "$take.wav" -o "$dir/g.csv" > /dev/null
"$exe" generate "$dir/model.safetensors" "$take.wav" -o "$dir/g.json" > /dev/null
"$exe" generate "$dir/model.safetensors" "$take.wav" -o "$dir/g.npy" > /dev/null
"$exe" view "$dir/g.bvh" "$take.bvh" --audio "$take.wav" --phases "$take.tsv" --joint-map synthetic -o "$dir/page.html" > /dev/null

browse() {  # browse ARGS... URL: headless Chromium with software WebGL
  timeout 120 chromium --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --window-size=900,600 --user-data-dir="$dir/profile" "$@" 2>/dev/null
}
t=6.43
browse --dump-dom "file://$dir/page.html?seek=$t" > "$dir/dom.html"
grep -q 'id="probe">{' "$dir/dom.html" || fail "the page reported nothing: $(grep -o 'id="probe">[^<]*' "$dir/dom.html")"
browse --screenshot="$dir/shot.png" "file://$dir/page.html?seek=$t" > /dev/null
[[ -s "$dir/shot.png" ]] || fail "no screenshot"

/usr/bin/python3 - "$dir" "$t" "$take.tsv" <<'PY' || fail "the page does not show the files' motion"
import csv, html, json, re, struct, sys, zlib
d, t, tsv = sys.argv[1], float(sys.argv[2]), sys.argv[3]
dom = open(d + "/dom.html").read()
probe = json.loads(html.unescape(re.search(r'id="probe">([^<]*)', dom).group(1)))
# The generated motion: the CSV's row at round(t * 100).
rows = list(csv.reader(l for l in open(d + "/g.csv") if not l.startswith("#")))
frame = round(t * 100)
assert probe["frames"][0] == frame, (probe["frames"], frame)
want = [float(v) for v in rows[1 + frame][2:]]
got = probe["drawn"][0]
assert len(got) == 63 and max(abs(a - b) for a, b in zip(got, want)) < 0.006, "drawn != the file at frame %d" % frame
assert probe["frames"][1] == round(t * 120)
# The phase label shown: the take's label at t.
label = [r[2] for r in csv.reader(open(tsv), delimiter="\t") if r[0] != "start" and float(r[0]) <= t < float(r[1])][0]
assert probe["phase"] == label, (probe["phase"], label)
# The screenshot: a PNG of 8-bit RGB(A) rows; blue (generated) and red (capture) skeleton pixels.
png = open(d + "/shot.png", "rb").read()
assert png[:8] == b"\x89PNG\r\n\x1a\n"
pos, idat, w = 8, b"", 0
while pos < len(png):
    n, kind = struct.unpack(">I4s", png[pos:pos + 8])
    body = png[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
        assert depth == 8 and ctype in (2, 6), (depth, ctype)
        bpp = 3 if ctype == 2 else 4
    elif kind == b"IDAT":
        idat += body
    pos += 12 + n
raw, stride = zlib.decompress(idat), w * bpp
prev, rows_px, i = bytearray(stride), [], 0
for y in range(h):
    f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
    i += 1 + stride
    for x in range(stride):
        a = line[x - bpp] if x >= bpp else 0
        b, c = prev[x], prev[x - bpp] if x >= bpp else 0
        if f == 1: line[x] = (line[x] + a) & 255
        elif f == 2: line[x] = (line[x] + b) & 255
        elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows_px.append(line)
    prev = line
blue, red = [], []
for y in range(40, h - 50):  # below the legend, above the controls
    line = rows_px[y]
    for x in range(w):
        r, g, b = line[x * bpp:x * bpp + 3]
        if b > 200 and r < 60 and g < 60: blue.append(x)
        if r > 200 and b < 60 and g < 60: red.append(x)
assert len(blue) > 80 and len(red) > 80, (len(blue), len(red))
assert max(blue) < min(red), "the generated skeleton is not left of the capture"
print("view_test: frame %d drawn as written, phase '%s', %d blue and %d red skeleton pixels" % (frame, label, len(blue), len(red)))
PY
# Every format generate writes, on one page: each drawn where the CSV puts the joints.
"$exe" view "$dir/g.csv" "$dir/g.json" "$dir/g.npy" --audio "$take.wav" -o "$dir/formats.html" > /dev/null
browse --dump-dom "file://$dir/formats.html?seek=$t" > "$dir/formats_dom.html"
/usr/bin/python3 - "$dir" "$t" <<'PY' || fail "the page does not show the CSV, JSON and NPY motion as written"
import csv, html, json, re, sys
d, t = sys.argv[1], float(sys.argv[2])
probe = json.loads(html.unescape(re.search(r'id="probe">([^<]*)', open(d + "/formats_dom.html").read()).group(1)))
rows = list(csv.reader(l for l in open(d + "/g.csv") if not l.startswith("#")))
frame = round(t * 100)
want = [float(v) for v in rows[1 + frame][2:]]
assert probe["frames"] == [frame] * 3, probe["frames"]
for name, got in zip(("csv", "json", "npy"), probe["drawn"]):
    assert len(got) == 63 and max(abs(a - b) for a, b in zip(got, want)) < 0.006, "%s drawn != the file at frame %d" % (name, frame)
print("view_test: CSV, JSON and NPY drawn as written at frame %d" % frame)
PY
echo "view_test: all checks passed"
