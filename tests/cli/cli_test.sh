#!/usr/bin/env bash
# `gesturecl devices`, and the checkpoint commands end to end: `gesturecl init` with a small
# config, `gesturecl inspect` on its checkpoint (layers, counts, metadata), and the errors for a
# bad config and a truncated checkpoint (exit status 1, the file named).
#   tests/cli/cli_test.sh path/to/gesturecl
set -euo pipefail
exe=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# `gesturecl devices`: every device line says whether the kernels' multiply-adds are fma or mad.
out=$("$exe" devices)
echo "$out"
[[ $out == *"fused multiply-add yes (kernels use fma)"* || $out == *"fused multiply-add no (kernels use mad)"* ]] ||
  fail "devices: the fused multiply-add"

cat > "$dir/small.toml" <<'TOML'
[generator]
dense = 32
gru = 24
[minibatch_discriminator]
kernels = 10
[model]
frames = 20
TOML
out=$("$exe" init -o "$dir/a.safetensors" -c "$dir/small.toml" --seed 3)
echo "$out"
[[ $out == *"init: 6 networks"*"seed 3"* ]] || fail "init output"
count=$(sed -E 's/.* networks, ([0-9]+) parameters.*/\1/' <<<"$out")

# Global options before or after the command; --quiet leaves a file-writing command silent
# (its file still written); --verbose shows each kernel build.
a=$("$exe" --device 0 devices | grep "^selected:")
b=$("$exe" devices --device 0 | grep "^selected:")
[[ $a == "$b" && $a == *"(--device 0)"* ]] || fail "--device after the subcommand: '$a' vs '$b'"
# devices names the kernel family the selected device gets, and why.
fam=$(GESTURECL_KERNEL_FAMILY=simt "$exe" devices | grep "^kernel family:")
[[ $fam == "kernel family: simt (GESTURECL_KERNEL_FAMILY=simt)" ]] || fail "devices' kernel family line: '$fam'"
out=$("$exe" init -o "$dir/q.safetensors" -c "$dir/small.toml" --seed 3 --quiet 2>&1)
[[ -z $out && -s "$dir/q.safetensors" ]] || fail "init --quiet printed '$out' or wrote nothing"
cmp -s "$dir/q.safetensors" "$dir/a.safetensors" || fail "init --quiet wrote another checkpoint"
out=$(GESTURECL_PROGRAM_CACHE=off "$exe" smoke --verbose 2>&1)
[[ $out == *"[gesturecl] built smoke.cl in "*" ms (-cl-std=CL1.2"* && $out == *"smoke: smoke_axpy"*"correct"* ]] ||
  fail "smoke --verbose: $out"

# The program cache (backend/program_cache.hpp): devices and --verbose say where it is; a first
# run leaves the program's entry (or, where this device's binaries cost more than its builds,
# the note saying so), and a second run loads what the first stored.
[[ $("$exe" devices | grep "^program cache:") == "program cache: $GESTURECL_CACHE_DIR/programs"* ]] ||
  fail "devices' program cache line: $("$exe" devices | grep "^program cache:")"
[[ $(GESTURECL_PROGRAM_CACHE=off "$exe" devices | grep "^program cache:") == "program cache: off (GESTURECL_PROGRAM_CACHE=off)" ]] ||
  fail "devices with the cache off"
cache="$dir/programs"
out=$(GESTURECL_PROGRAM_CACHE="$cache" "$exe" smoke --verbose 2>&1)
[[ $out == *"[gesturecl] program cache: $cache"* && $out == *"built smoke.cl in "* ]] || fail "a first smoke with a cache: $out"
entries=$(find "$cache" -name '*.bin' | wc -l)
notes=$(find "$cache" -name '*.no-store.txt' | wc -l)
(( entries + notes >= 1 )) || fail "a first run stored nothing and left no note in $cache"
out=$(GESTURECL_PROGRAM_CACHE="$cache" "$exe" smoke --verbose 2>&1)
if (( entries > 0 )); then
  [[ $out == *"[gesturecl] loaded smoke.cl from $cache/"*".bin in "* && $out != *"built smoke.cl"* ]] ||
    fail "a second smoke did not load the first one's program: $out"
  # A damaged entry is built again (and the run still correct).
  for f in "$cache"/*.bin; do printf 'gesturecl program cache 1\nrubbish' > "$f"; done
  out=$(GESTURECL_PROGRAM_CACHE="$cache" "$exe" smoke --verbose 2>&1)
  [[ $out == *"built smoke.cl"* && $out == *"correct"* ]] || fail "a damaged entry: $out"
else
  [[ $("$exe" devices | grep "^program cache:") == *"program cache: "* ]] || fail "devices"
  out=$(GESTURECL_PROGRAM_CACHE="$cache" "$exe" devices | grep "^program cache:")
  [[ $out == *"its binaries cost more than its builds"* ]] || fail "devices does not say why nothing is stored: $out"
fi
out=$("$exe" smoke 2>&1)
[[ $out != *"[gesturecl] built"* ]] || fail "a kernel build reported without --verbose: $out"

out=$("$exe" inspect "$dir/a.safetensors")
echo "$out"
[[ $out == *"stage init, step 0"* ]] || fail "inspect: stage"
[[ $out == *"normalisation (none)"* ]] || fail "inspect: no normalisation without --dataset"
[[ $out == *"GRU 32 -> 24"* ]] || fail "inspect: the generator's GRU"
[[ $out == *"BiLSTM 128 -> 2 x 128"* ]] || fail "inspect: the classifier's BiLSTM"
# Per frame (63 values), the similarities alone into the input transformation (the defaults).
[[ $out == *"MinibatchDiscrimination 63 -> 73 (10 kernels x 5 dims)"* ]] || fail "inspect: minibatch"
# Figure 6 b: the input transformation, then the second feed-forward layer.
[[ $out == *"fc_in        Dense 10 -> 256"*"fc_hidden    Dense 256 -> 256"*"fc_out       Dense 256 -> 1"* ]] ||
  fail "inspect: the minibatch discriminator's feed-forward layers"
total=$(grep -E "^  total" <<<"$out" | sed -E 's/^  total ([0-9,]+) parameters.*/\1/; s/,//g')
[[ $total == "$count" ]] || fail "inspect total $total != init's $count"

out=$("$exe" inspect --config "$dir/a.safetensors")
[[ $out == *"gru = 24"* ]] || fail "inspect --config does not print the config"

printf '[generator]\nsize = 3\n' > "$dir/bad.toml"
if err=$("$exe" init -o "$dir/b.safetensors" -c "$dir/bad.toml" 2>&1); then fail "a bad config was accepted"; fi
echo "$err"
[[ $err == *"bad.toml:2:1: unknown key 'size' in [generator]"* ]] || fail "bad config message"
[[ ! -e "$dir/b.safetensors" ]] || fail "a checkpoint was written for a bad config"

head -c 1000 "$dir/a.safetensors" > "$dir/cut.safetensors"
if err=$("$exe" inspect "$dir/cut.safetensors" 2>&1); then fail "a truncated checkpoint was accepted"; fi
echo "$err"
[[ $err == *"cut.safetensors"*"not a valid safetensors file"* ]] || fail "truncated checkpoint message"
# prepare: a take whose motion (CMU 01_01, 23 s) is far longer than its speech (7 s) is reported
# with both files and skipped; with no take left, prepare fails.
wav=/usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-0870.wav
bvh=/usr/share/assimp/models/BVH/01_01.bvh
if [[ -e $wav && -e $bvh ]]; then
  mkdir -p "$dir/data"
  cp "$wav" "$dir/data/take1.wav"
  cp "$bvh" "$dir/data/take1.bvh"
  if out=$("$exe" prepare "$dir/data" -o "$dir/cache" --joint-map cmu 2>&1); then fail "prepare succeeded without a usable take"; fi
  echo "$out"
  [[ $out == *"[1/1] skipped take1: "*"take1.bvh: the motion lasts"*"more than the tolerance of 0.5"* ]] || fail "prepare's report"
  [[ $out == *"no take could be prepared"* ]] || fail "prepare's final error"
fi
# synth -> prepare -> init --dataset: the normalisation reaches the checkpoint.
if command -v espeak-ng >/dev/null; then
  "$exe" synth -o "$dir/syn" --minutes 0.1 --seed 2 --take-seconds 6
  [[ -e "$dir/syn/synth_001.wav" && -e "$dir/syn/synth_001.bvh" && -e "$dir/syn/synth_001.tsv" ]] || fail "synth files"
  "$exe" prepare "$dir/syn" -o "$dir/syncache" --joint-map synthetic
  "$exe" init -o "$dir/n.safetensors" -c "$dir/small.toml" --dataset "$dir/syncache"
  out=$("$exe" inspect "$dir/n.safetensors")
  [[ $out == *"normalisation 27 speech and 63 motion features' means and deviations"* ]] || fail "normalisation in the checkpoint"
fi

# `gesturecl conformance`: two families pass and write their JSON; a broken kernel (through
# GESTURECL_KERNEL_DIR) exits 1 naming the mismatch; an unknown family is refused.
out=$("$exe" conformance --quick --no-peer --family softmax --family reductions --json "$dir/conf.json" 2>&1) ||
  fail "conformance exited $? on two healthy families: $out"
[[ $out == *"softmax     pass"*"reductions  pass"*"all 2 families pass"* ]] || fail "conformance table: $out"
grep -q '"pass": true' "$dir/conf.json" || fail "conformance --json"
mkdir "$dir/kernels"
cp "$(dirname "$0")/../../kernels/"*.cl "$dir/kernels/"
sed -i 's|1.0f / s;|1.0f / (s + s);|' "$dir/kernels/softmax.cl"
set +e
out=$(GESTURECL_KERNEL_DIR="$dir/kernels" "$exe" conformance --quick --no-peer --family softmax 2>&1)
status=$?
set -e
[[ $status == 1 ]] || fail "conformance on a broken softmax exited $status"
[[ $out == *"softmax     FAIL"*"first mismatch: rows1_C1 y[0]: got 0.5, expected 1"* ]] || fail "conformance FAIL line: $out"
set +e
out=$("$exe" conformance --quick --family softmax --json "$dir/no/such/folder/c.json" 2>&1)
status=$?
set -e
[[ $status == 1 && $out == *"$dir/no/such/folder/c.json: cannot write the report there"* && $out != *"softmax     pass"* ]] ||
  fail "conformance --json into a missing folder: $status $out"
set +e
out=$("$exe" conformance --quick --family nosuch 2>&1)
status=$?
set -e
[[ $status == 1 && $out == *"no kernel family 'nosuch'"* ]] || fail "unknown family: $status $out"
echo "cli_test: all checks passed"
