#!/usr/bin/env bash
# One writer per folder (io/folder_lock.hpp): a second `train` into a run folder another is
# writing, a second `prepare` into a cache being prepared, a `train` reading a cache being
# replaced and a `synth` into a corpus that `prepare` is reading are each refused with one line
# naming the folder and the process holding it, and the first finishes unharmed; a killed run's
# lock does not block its --resume; `inspect` and `generate` reading a run while `train` writes
# it see only complete files.
#   tests/faults/folder_lock_test.sh path/to/gesturecl
set -euo pipefail
exe=$1
# shellcheck source=tests/faults/tiny_run.sh
source "$(dirname "$0")/tiny_run.sh"
tiny_corpus 300 300 3 5

# refused WANT CMD...: the command fails with one line naming WANT.
refused() {
  local want=$1; shift
  local out
  if out=$("$@" 2>&1 >/dev/null); then fail "accepted while the folder was in use: $*"; fi
  [[ $(printf '%s\n' "$out" | grep -c .) == 1 ]] || fail "not one line: $out"
  [[ $out == "gesturecl: error: "*"$want"* ]] || fail "'$*' said: $out (wanted: $want)"
}
wait_for() {  # wait_for TEST... : up to 60 s
  for _ in $(seq 1 1200); do "$@" 2>/dev/null && return 0; sleep 0.05; done
  fail "timed out waiting for: $*"
}

# Two trains, one folder: the second is refused naming the first; the first finishes.
"$exe" train "$dir/cache" -o "$dir/run" -c "$dir/tiny.toml" >"$dir/first.log" 2>&1 &
first=$!
wait_for grep -q '"stage":"pretrain"' "$dir/run/metrics.jsonl"
refused "run: in use by process $first (" "$exe" train "$dir/cache" -o "$dir/run" -c "$dir/tiny.toml"
refused "in use by process $first" "$exe" train "$dir/cache" -o "$dir/run/" -c "$dir/tiny.toml" --resume
# Readers of the running run see complete files only.
for _ in $(seq 1 5); do
  for f in "$dir"/run/*.safetensors "$dir"/run/history/*.safetensors; do
    [[ -e $f ]] || continue
    # (resume.safetensors may go between the test and the read, and come back: "does not
    # exist" is no partial file.)
    "$exe" inspect "$f" >/dev/null 2>"$dir/inspect.err" || grep -qi "does not exist\|no such file" "$dir/inspect.err" ||
      fail "inspect of $f during training: $(cat "$dir/inspect.err")"
  done
done
wait "$first" || fail "the first train failed: $(tail -3 "$dir/first.log")"
[[ -e "$dir/run/model.safetensors" ]] || fail "the first train wrote no model"
"$exe" generate "$dir/run" "$dir/corpus/synth_001.wav" -o "$dir/g.csv" >/dev/null

# A killed run leaves its lock file and no lock: --resume goes on.
"$exe" train "$dir/cache" -o "$dir/killed" -c "$dir/tiny.toml" >/dev/null 2>&1 &
pid=$!
wait_for grep -q '"stage":"pretrain","step":40' "$dir/killed/metrics.jsonl"
kill -9 "$pid"; wait "$pid" 2>/dev/null || true
[[ -e "$dir/.killed.lock" ]] || fail "no lock file beside the run folder"
"$exe" train "$dir/cache" -o "$dir/killed" -c "$dir/tiny.toml" --resume --stages classifier,pretrain >/dev/null ||
  fail "--resume after a kill was refused"

# generate reading a run while a new train writes it: the model it reads is complete (the
# finished run's, until the new one replaces it whole).
"$exe" train "$dir/cache" -o "$dir/run" -c "$dir/tiny.toml" >/dev/null 2>&1 &
second=$!
while kill -0 "$second" 2>/dev/null; do
  "$exe" generate "$dir/run" "$dir/corpus/synth_002.wav" -o "$dir/g2.csv" >/dev/null 2>"$dir/gen.err" ||
    fail "generate beside a running train: $(cat "$dir/gen.err")"
done
wait "$second" || fail "the second train failed"

# Two prepares, one cache: the second is refused while the first writes.
"$exe" prepare "$dir/corpus" -o "$dir/cache2" -c "$dir/tiny.toml" --joint-map synthetic >"$dir/prep.log" 2>&1 &
prep=$!
wait_for compgen -G "$dir/cache2.partial-*" >/dev/null
refused "cache2: in use by process $prep (" "$exe" prepare "$dir/corpus" -o "$dir/cache2" -c "$dir/tiny.toml" --joint-map synthetic
# A train reading a cache that is being replaced is refused too.
if [[ -d "$dir/cache" ]]; then
  "$exe" prepare "$dir/corpus" -o "$dir/cache" -c "$dir/tiny.toml" --joint-map synthetic >"$dir/prep3.log" 2>&1 &
  prep3=$!
  wait_for compgen -G "$dir/cache.partial-*" >/dev/null
  refused "cache: in use by process $prep3 (" "$exe" train "$dir/cache" -o "$dir/run3" -c "$dir/tiny.toml"
  [[ ! -e "$dir/run3" ]] || fail "a refused train made its run folder"
  wait "$prep3" || fail "the prepare replacing the cache failed"
fi
wait "$prep" || fail "the first prepare failed: $(tail -3 "$dir/prep.log")"
# A synth into a corpus that a reader holds (prepare's shared lock, here held by util-linux
# flock for as long as the check needs) is refused naming the reader.
flock -s -o "$dir/.corpus.lock" sleep 60 &
reader=$!
wait_for grep -q "FLOCK.*READ *$reader " /proc/locks
refused "corpus: in use by process $reader (flock" "$exe" synth -o "$dir/corpus" --minutes 1 --seed 9
kill "$reader"; wait "$reader" 2>/dev/null || true
"$exe" synth -o "$dir/corpus" --minutes 1 --seed 9 >/dev/null || fail "synth refused once the reader was gone"
[[ -e "$dir/cache2/dataset.json" ]] || fail "the first prepare wrote no dataset.json"
echo "PASS: second writers refused naming the first; stale locks free; readers see complete files"
