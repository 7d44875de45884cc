#!/usr/bin/env bash
# A folder in the GENEA 2020 layout (Audio/ and Motion/ matched by name) without phase
# annotations, from `prepare` to the page, through the command as the README's walkthrough runs
# it: prepare reads the sibling folders and says once that no take has phase annotations; train
# leaves out the phase classifier and the phase discriminator (no classifier or phase_pretrain
# stage, eq. 3 without its phase term) and says why; the model generates, evaluates without the
# phase measures and plays in the viewer; asking for the classifier stage on that dataset is
# refused in one line naming the cache.
#   tests/train/unannotated_test.sh path/to/gesturecl
set -euo pipefail
exe=$1
dir=$(mktemp -d)
trap '[[ -n ${KEEP:-} ]] || rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v espeak-ng >/dev/null || { echo "SKIP: espeak-ng is not installed"; exit 0; }

{ cat "$(dirname "$0")/tiny_networks.toml"; cat <<'TOML'
[train]
batch = 4
log_every = 10
checkpoint_every = 50
[train.pretrain]
steps = 40
history_every = 20
[train.motion_pretrain]
steps = 10
[train.adversarial]
steps = 20
TOML
} > "$dir/tiny.toml"
"$exe" synth -o "$dir/synth" --minutes 1 --seed 4 --take-seconds 30 >/dev/null
mkdir -p "$dir/corpus/Audio" "$dir/corpus/Motion"
mv "$dir"/synth/*.wav "$dir/corpus/Audio/"
mv "$dir"/synth/*.bvh "$dir/corpus/Motion/"   # the phase annotations (.tsv) stay behind

"$exe" prepare "$dir/corpus" -o "$dir/cache" -c "$dir/tiny.toml" --joint-map synthetic > "$dir/prepare.log" 2>&1 ||
  { cat "$dir/prepare.log"; fail "prepare of the GENEA layout"; }
grep -q "takes matched by name across the folders Audio/, Motion/" "$dir/prepare.log" || { cat "$dir/prepare.log"; fail "the layout line"; }
[[ $(grep -c "no take has phase annotations" "$dir/prepare.log") == 1 ]] || { cat "$dir/prepare.log"; fail "said once"; }
grep -q "^prepare: 2 takes" "$dir/prepare.log" || { cat "$dir/prepare.log"; fail "both takes prepared"; }

"$exe" train "$dir/cache" -o "$dir/run" -c "$dir/tiny.toml" > "$dir/train.log" 2>&1 || { cat "$dir/train.log"; fail "train"; }
grep -q "has no phase annotations: the phase classifier and the phase discriminator are left out" "$dir/train.log" ||
  { cat "$dir/train.log"; fail "train says why the classifier is left out"; }
grep -q "^\[classifier\] left out with the phase discriminator" "$dir/train.log" || fail "the classifier stage is left out"
grep -q "eq. 3 weights phase 0 " "$dir/train.log" || { grep "eq. 3" "$dir/train.log"; fail "eq. 3 without its phase term"; }
for f in classifier.safetensors phase_pretrain.safetensors; do [[ ! -e $dir/run/$f ]] || fail "$f was written"; done
for f in pretrain.safetensors motion_pretrain.safetensors adversarial.safetensors model.safetensors; do
  [[ -f $dir/run/$f ]] || fail "$f is missing"
done
! grep -q '"stage":"classifier"' "$dir/run/metrics.jsonl" || fail "the classifier was trained"

"$exe" inspect "$dir/run/model.safetensors" > "$dir/inspect.log" || fail "inspect"
# The model says where it comes from: the build, the device, the dataset, the steps it ran.
grep -q "^  stage adversarial, step 20$" "$dir/inspect.log" || { cat "$dir/inspect.log"; fail "the model's step"; }
grep -Eq "^  built from gesturecl [0-9.]+, commit ([0-9a-f]{40}(-dirty)?|unknown)$" "$dir/inspect.log" || { cat "$dir/inspect.log"; fail "the build"; }
grep -q "^  trained on .*driver" "$dir/inspect.log" || { cat "$dir/inspect.log"; fail "the device"; }
grep -Eq "^  dataset .*/cache: 2 takes, 60 s, dataset.json FNV-1a [0-9a-f]{16}$" "$dir/inspect.log" || { cat "$dir/inspect.log"; fail "the dataset"; }
grep -q "^  steps per stage: adversarial 20 motion_pretrain 10 pretrain 40$" "$dir/inspect.log" || { cat "$dir/inspect.log"; fail "the stages' steps"; }
grep -Eq "^  training skeleton, bone lengths \(cm, from each joint's parent\): spine [0-9.]+ .* right_pinky_tip [0-9.]+$" "$dir/inspect.log" ||
  { cat "$dir/inspect.log"; fail "the training skeleton"; }
# The rotation BVH takes the training skeleton's lengths: the forearm (left_elbow -> left_wrist) in
# the file is the one inspect reports.
want=$(grep -o "left_wrist [0-9.]*" "$dir/inspect.log" | head -1 | cut -d' ' -f2)
"$exe" generate "$dir/run" "$dir/corpus/Audio/synth_001.wav" -o "$dir/gen.bvh" >/dev/null || fail "generate"
got=$(awk '/JOINT left_wrist$/ {getline; getline; printf "%.3f", sqrt($2*$2 + $3*$3 + $4*$4); exit}' "$dir/gen.bvh")
awk -v a="$got" -v b="$want" 'BEGIN {exit !(a - b < 0.06 && b - a < 0.06)}' ||
  fail "the BVH's forearm is $got cm, the training skeleton's $want"
"$exe" eval "$dir/run" --json "$dir/eval.json" > "$dir/eval.log" 2>&1 || { cat "$dir/eval.log"; fail "eval"; }
grep -q "classifier: none in the model" "$dir/eval.log" || { cat "$dir/eval.log"; fail "eval says there is no classifier"; }
grep -q '"beat_consistency"' "$dir/eval.json" || fail "eval's beat consistency"
"$exe" view "$dir/gen.bvh" --audio "$dir/corpus/Audio/synth_001.wav" -o "$dir/page.html" >/dev/null || fail "view"
[[ -s $dir/page.html ]] || fail "the page is empty"

if "$exe" train "$dir/cache" -o "$dir/run2" -c "$dir/tiny.toml" --stages classifier > "$dir/refused.log" 2>&1; then
  fail "--stages classifier on a dataset without annotations was accepted"
fi
grep -q "has no phase annotations, so there is no phase classifier" "$dir/refused.log" || { cat "$dir/refused.log"; fail "the refusal"; }
[[ ! -e $dir/run2 ]] || fail "the refused run left a folder"
echo "PASS: a GENEA-layout folder without phase annotations: prepare, train without the classifier, generate, eval, view"
