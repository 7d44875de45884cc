#!/usr/bin/env bash
# `gesturecl train` end to end through the command: a run killed with SIGKILL partway (in
# generator pretraining, then again in adversarial training) and resumed with --resume ends
# with the same bits in every stage result and the final model as an uninterrupted run of the
# same config; and the command's refusals (an unknown stage or discriminator, --resume with
# another config, a missing stage result, a batch too large for the takes, which leaves no run
# folder behind); and --mse-only, whose final model is the pretrained generator.
#   tests/train/resume_test.sh path/to/gesturecl
set -euo pipefail
exe=$1
dir=$(mktemp -d)
trap 'kill -9 $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v espeak-ng >/dev/null || { echo "SKIP: espeak-ng is not installed"; exit 0; }

{ cat "$(dirname "$0")/tiny_networks.toml"; cat <<'TOML'
[train]
batch = 4
log_every = 100
checkpoint_every = 25
[train.classifier]
steps = 50
validate_every = 25
[train.pretrain]
steps = 600
history_every = 100
[train.phase_pretrain]
max_steps = 40
[train.motion_pretrain]
steps = 30
[train.adversarial]
steps = 400
TOML
} > "$dir/tiny.toml"
"$exe" synth -o "$dir/corpus" --minutes 1 --seed 3 --take-seconds 60 >/dev/null
"$exe" prepare "$dir/corpus" -o "$dir/cache" -c "$dir/tiny.toml" --joint-map synthetic >/dev/null

"$exe" train "$dir/cache" -o "$dir/whole" -c "$dir/tiny.toml" > "$dir/whole.log"

# Kill when the metrics log shows `stage` at step >= `at` (past a periodic checkpoint).
kill_at() {
  local stage=$1 at=$2 pid=$3
  for _ in $(seq 1 3000); do  # up to 150 s: CI machines are loaded
    if grep -q "\"stage\":\"$stage\"" "$dir/cut/metrics.jsonl" 2>/dev/null; then
      last=$(grep "\"stage\":\"$stage\"" "$dir/cut/metrics.jsonl" | tail -1 | sed -E 's/.*"step":([0-9]+).*/\1/')
      if [[ $last -ge $at ]]; then kill -9 "$pid"; wait "$pid" 2>/dev/null || true; return 0; fi
    fi
    kill -0 "$pid" 2>/dev/null || fail "the run ended before it could be killed in $stage"
    sleep 0.05
  done
  fail "the run never reached $stage step $at"
}
"$exe" train "$dir/cache" -o "$dir/cut" -c "$dir/tiny.toml" > "$dir/cut1.log" 2>&1 &
kill_at pretrain 130 $!
[[ -e "$dir/cut/resume.safetensors" ]] || fail "no periodic checkpoint after the kill"
[[ ! -e "$dir/cut/model.safetensors" ]] || fail "a model after a kill in pretraining"
"$exe" train "$dir/cache" -o "$dir/cut" -c "$dir/tiny.toml" --resume > "$dir/cut2.log" 2>&1 &
kill_at adversarial 120 $!
grep -q "\[classifier\] done before" "$dir/cut2.log" || fail "the resumed run redid the classifier"
grep -q "\[pretrain\] resuming at step" "$dir/cut2.log" || fail "the resumed run did not continue pretraining"
"$exe" train "$dir/cache" -o "$dir/cut" -c "$dir/tiny.toml" --resume > "$dir/cut3.log"
grep -q "\[adversarial\] resuming at step" "$dir/cut3.log" || fail "the second resume did not continue adversarial training"
for f in classifier pretrain phase_pretrain motion_pretrain adversarial model history/h_0003 history/h_0006; do
  cmp -s "$dir/whole/$f.safetensors" "$dir/cut/$f.safetensors" || fail "$f.safetensors differs after kill + resume"
done
# The metrics log of the resumed run has each step once.
n=$(grep -c '"stage":"adversarial","step"' "$dir/cut/metrics.jsonl" || true)
[[ $n == 400 ]] || fail "metrics.jsonl holds $n adversarial steps, not 400"

expect_error() {
  local want=$1; shift
  if out=$("$exe" "$@" 2>&1); then fail "accepted: $*"; fi
  [[ $out == *"$want"* ]] || fail "'$*' said: $out (wanted: $want)"
}
expect_error "unknown stage 'pretraining'" train "$dir/cache" -o "$dir/x" -c "$dir/tiny.toml" --stages pretraining
expect_error "unknown discriminator 'realism'" train "$dir/cache" -o "$dir/x" -c "$dir/tiny.toml" --without realism
expect_error "no discriminator with a weight above 0" train "$dir/cache" -o "$dir/x" -c "$dir/tiny.toml" --without phase,motion,minibatch,displacement
sed 's/steps = 400/steps = 401/' "$dir/tiny.toml" > "$dir/other.toml"
expect_error "made with another config" train "$dir/cache" -o "$dir/cut" -c "$dir/other.toml" --resume
expect_error "pretrain.safetensors: missing" train "$dir/cache" -o "$dir/fresh" -c "$dir/tiny.toml" --stages adversarial
# eval on the finished run: its tables, and a JSON report with every section.
"$exe" eval "$dir/whole" --json "$dir/eval.json" > "$dir/eval.log"
grep -q "Overall" "$dir/eval.log" || fail "eval printed no classifier table: $(cat "$dir/eval.log")"
grep -q "kinematic Fréchet distance" "$dir/eval.log" || fail "eval printed no Fréchet distance"
/usr/bin/python3 - "$dir/eval.json" <<'PY' || fail "eval's JSON report is incomplete"
import json, math, sys
r = json.load(open(sys.argv[1]))
assert r["split"] == "validation" and r["windows"] > 0
assert 0 <= r["classifier"]["weighted_f1"] <= 1 and len(r["classifier"]["per_class"]) == 4
assert set(r["discriminators"]) == {"phase", "motion", "minibatch", "displacement"}
m = r["motion"]
for k in ("spread_ratio_arms", "finger_error_cm2"):
    assert math.isfinite(m[k]) and m[k] >= 0, k
assert 0 <= m["wrist_speed_cm_s"]["hellinger"] <= 1
assert 0 <= r["phases"]["share_distance"] <= 1 and r["frechet"]["distance"] >= 0
# The output view: whole validation segments through generate's path, at 100 and 20 fps.
o = r["output"]
assert o["sequences"] > 0 and o["seconds"] > 0
for rate, fps in (("at_100fps", 100), ("at_20fps", 20)):
    k = o[rate]
    assert k["fps"] == fps, rate
    for key in ("wrist_speed_cm_s", "wrist_acceleration_cm_s2", "wrist_jerk_cm_s3"):
        assert k[key]["real"] > 0 and math.isfinite(k[key]["generated"]), (rate, key)
    assert 0 <= k["wrist_speed_cm_s"]["hellinger"] <= 1 and 0 <= k["genea"]["speed_hellinger"] <= 1
    assert k["genea"]["jerk_cm_s3"]["real"] > 0 and k["genea"]["acceleration_cm_s2"]["real"] > 0
assert 0.9 < o["speed_ratio_100_to_20"] < 1.1, o["speed_ratio_100_to_20"]
assert o["line_20hz"]["generated"] < 2, o["line_20hz"]
b = o["beats"]
assert b["prosodic_peaks_per_s"] > 0
for who in ("real", "generated"):
    assert 0 <= b["beat_consistency"][who] <= 1, who
    assert 0 <= o["phases_vs_annotation"]["weighted_f1"][who] <= 1, who
assert 0 <= b["stroke_onsets_on_peaks"]["annotated"] <= 1
PY
# The pictures (matplotlib): eval's training curves and velocity histograms, and Fig. 1's panels
# of a take against the run's motion generated for it.
if /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
  "$exe" eval "$dir/whole" --plots "$dir/plots" > /dev/null
  "$exe" generate "$dir/whole" "$dir/corpus/synth_001.wav" -o "$dir/g20.csv" --fps 20 > /dev/null
  /usr/bin/python3 "$(dirname "$0")/../../scripts/plots.py" fig1 "$dir/cache/takes/synth_001.safetensors" \
    "$dir/plots/fig1.png" whole="$dir/g20.csv" > /dev/null
  for png in training_curves velocity_histograms fig1; do
    [[ $(head -c 8 "$dir/plots/$png.png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "$png.png is not a PNG"
    [[ $(stat -c %s "$dir/plots/$png.png") -gt 10000 ]] || fail "$png.png is nearly empty"
  done
else
  echo "resume_test: plots skipped (python3-matplotlib is not installed)"
fi
mkdir -p "$dir/empty_run"
expect_error "model.safetensors: missing" eval "$dir/empty_run" --data "$dir/cache"

# A refused run leaves no run folder behind.
sed 's/^batch = 4$/batch = 4000/' "$dir/tiny.toml" > "$dir/huge.toml"
expect_error "is too large for its takes" train "$dir/cache" -o "$dir/refused" -c "$dir/huge.toml"
[[ ! -e "$dir/refused" ]] || fail "a refused run left $dir/refused behind"

# --mse-only: the pretrained generator is the final model, and the later stages do not run.
"$exe" train "$dir/cache" -o "$dir/mse" -c "$dir/tiny.toml" --mse-only > "$dir/mse.log"
[[ -e "$dir/mse/model.safetensors" && -e "$dir/mse/pretrain.safetensors" ]] || fail "--mse-only wrote no model"
[[ ! -e "$dir/mse/phase_pretrain.safetensors" && ! -e "$dir/mse/adversarial.safetensors" ]] || fail "--mse-only ran later stages"
"$exe" inspect "$dir/mse/model.safetensors" | grep -q "stage mse_only" || fail "--mse-only's model is not the pretrained one: $("$exe" inspect "$dir/mse/model.safetensors")"
cmp -s "$dir/whole/pretrain.safetensors" "$dir/mse/pretrain.safetensors" || fail "--mse-only's pretraining differs from the full run's"
# A full disk at checkpoint time, on a tmpfs holding the classifier's run folder and 12 KiB more
# (root only; skipped otherwise): the first checkpoint of pretraining (18 KiB) does not fit. The
# run stops with one line naming the file and the problem, keeps the classifier's result as it
# was, and leaves no partial file.
"$exe" train "$dir/cache" -o "$dir/cls" -c "$dir/tiny.toml" --stages classifier > /dev/null
mkdir -p "$dir/small"
kib=$(( $(du -sk "$dir/cls" | cut -f1) + 12 ))
if mount -t tmpfs -o size=${kib}k tmpfs "$dir/small" 2>/dev/null; then
  trap 'kill -9 $(jobs -p) 2>/dev/null || true; umount "$dir/small" 2>/dev/null || true; rm -rf "$dir"' EXIT
  cp -r "$dir/cls" "$dir/small/run"
  if out=$("$exe" train "$dir/cache" -o "$dir/small/run" -c "$dir/tiny.toml" --stages pretrain 2>&1); then
    fail "pretraining on a full disk succeeded"
  fi
  # Whichever file fills the disk (a checkpoint, or the metrics log it appends to) is named.
  [[ $out == *"gesturecl: error: $dir/small/run/"*".safetensors: cannot write (No space left on device)"* ||
     $out == *"gesturecl: error: $dir/small/run/metrics.jsonl: cannot append (disk full?)"* ]] ||
    fail "on a full disk it said: $out"
  cmp -s "$dir/cls/classifier.safetensors" "$dir/small/run/classifier.safetensors" ||
    fail "the full disk cost the classifier's result"
  [[ -z $(find "$dir/small" -name '*.tmp') ]] || fail "a partial file was left: $(find "$dir/small" -name '*.tmp')"
  umount "$dir/small"
else
  echo "resume_test: full-disk check skipped (mounting a tmpfs needs root)"
fi
echo "resume_test: all checks passed"
