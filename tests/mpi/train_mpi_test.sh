#!/usr/bin/env bash
# `mpirun -np 2 gesturecl train` end to end (label mpi), on a synthetic corpus with the demo's
# networks (configs/demo.toml) and short stages:
#   rerun  the whole five-stage schedule twice with 2 ranks: every stage result, history snapshot
#          and the final model are the same bytes (deterministic sums over the ranks); the
#          metrics log has one line per step and the console one progress line per log step
#          (rank 0 alone writes and prints);
#   kill   rank 1 killed with SIGKILL in adversarial training, after a periodic checkpoint: the
#          job ends (no hang) with an error that names the killed rank, the checkpoint is intact
#          (it loads), a resume with 1 rank is refused naming both counts, and `--resume` with 2
#          ranks finishes the run with the same bytes as an uninterrupted run.
#   tests/mpi/train_mpi_test.sh rerun|kill path/to/gesturecl
set -euo pipefail
mode=$1
exe=$(realpath "$2")
here=$(cd "$(dirname "$0")" && pwd)
mpi="$here/run_mpi.sh"
dir=$(mktemp -d)
trap 'kill -9 $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v espeak-ng >/dev/null || { echo "SKIP: espeak-ng is not installed"; exit 0; }

{ sed -n '/^\[train\]/q;p' "$here/../../configs/demo.toml"; cat <<'TOML'
[train]
batch = 8
log_every = 20
checkpoint_every = 20
[train.classifier]
steps = 30
validate_every = 15
[train.pretrain]
steps = 40
history_every = 20
[train.phase_pretrain]
max_steps = 20
[train.motion_pretrain]
steps = 20
[train.adversarial]
steps = 60
TOML
} > "$dir/short.toml"
"$exe" synth -o "$dir/corpus" --minutes 2 --seed 5 --take-seconds 60 >/dev/null
"$exe" prepare "$dir/corpus" -o "$dir/cache" -c "$dir/short.toml" --joint-map synthetic >/dev/null

same_results() {  # every .safetensors of run $1 equals run $2's
  local n=0
  for f in "$dir/$1"/*.safetensors "$dir/$1"/history/*.safetensors; do
    cmp -s "$f" "$dir/$2/${f#"$dir/$1/"}" || fail "$1 and $2 differ in ${f#"$dir/$1/"}"
    n=$((n + 1))
  done
  [[ $n -ge 8 ]] || fail "only $n result files in $1"
  echo "$1 = $2: $n files, the same bytes"
}

case $mode in
rerun)
  "$mpi" 2 "$exe" train "$dir/cache" -o "$dir/a" -c "$dir/short.toml" > "$dir/a.log" 2>&1 || { cat "$dir/a.log"; fail "run a"; }
  "$mpi" 2 "$exe" train "$dir/cache" -o "$dir/b" -c "$dir/short.toml" > "$dir/b.log" 2>&1 || { cat "$dir/b.log"; fail "run b"; }
  grep -q "data-parallel on 2 ranks" "$dir/a.log" || fail "the run did not say it was data-parallel"
  [[ -e "$dir/a/model.safetensors" ]] || fail "no model"
  same_results a b
  # One log line per step: rank 0 alone writes (the classifier adds its summary line).
  n=$(grep -c '"stage":"pretrain"' "$dir/a/metrics.jsonl")
  [[ $n -eq 40 ]] || fail "the metrics log has $n pretrain lines, not 40"
  lines=$(grep -c '^\[pretrain\] step' "$dir/a.log")
  [[ $lines -eq 2 ]] || fail "$lines pretrain progress lines, not 2 (one rank prints)"
  echo "rerun: ok"
  ;;
kill)
  cp "$dir/short.toml" "$dir/long.toml"
  sed -i 's/^steps = 60$/steps = 400/' "$dir/long.toml"
  "$mpi" 2 "$exe" train "$dir/cache" -o "$dir/whole" -c "$dir/long.toml" > "$dir/whole.log" 2>&1 || { cat "$dir/whole.log"; fail "the uninterrupted run"; }
  "$mpi" 2 "$exe" train "$dir/cache" -o "$dir/cut" -c "$dir/long.toml" > "$dir/cut.log" 2>&1 &
  job=$!
  victim=""
  for _ in $(seq 1 3000); do  # up to 300 s
    if grep -q '"stage":"adversarial","step":4[0-9]' "$dir/cut/metrics.jsonl" 2>/dev/null; then
      for p in $(pgrep -f "train $dir/cache -o $dir/cut" || true); do
        if tr '\0' '\n' < "/proc/$p/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1'; then victim=$p; fi
      done
      [[ -n $victim ]] && break
    fi
    kill -0 $job 2>/dev/null || { cat "$dir/cut.log"; fail "the run ended before it could be killed"; }
    sleep 0.1
  done
  [[ -n $victim ]] || fail "rank 1 was never found in adversarial training"
  kill -9 "$victim"
  # The job must end, not hang: 60 s at most.
  for _ in $(seq 1 600); do kill -0 $job 2>/dev/null || break; sleep 0.1; done
  if kill -0 $job 2>/dev/null; then fail "the job still runs 60 s after rank 1 was killed (a hang)"; fi
  status=0
  wait $job || status=$?
  [[ $status -ne 0 ]] || fail "the job exited 0 after a rank was killed"
  grep -qiE "rank 1|signal 9|killed" "$dir/cut.log" || { cat "$dir/cut.log"; fail "no error naming the killed rank"; }
  echo "the job ended with status $status: $(grep -iE 'rank 1|signal 9' "$dir/cut.log" | head -1)"
  [[ -e "$dir/cut/resume.safetensors" ]] || fail "no periodic checkpoint after the kill"
  [[ ! -e "$dir/cut/model.safetensors" ]] || fail "a model after a kill in adversarial training"
  "$exe" inspect "$dir/cut/resume.safetensors" > /dev/null || fail "the last checkpoint does not load"
  # Another rank count is refused, naming both.
  if "$exe" train "$dir/cache" -o "$dir/cut" -c "$dir/long.toml" --resume > "$dir/one.log" 2>&1; then
    fail "a resume with 1 rank of a 2-rank checkpoint was accepted"
  fi
  grep -q "taken with 2 rank(s), this run has 1" "$dir/one.log" || { cat "$dir/one.log"; fail "the refusal does not name the counts"; }
  "$mpi" 2 "$exe" train "$dir/cache" -o "$dir/cut" -c "$dir/long.toml" --resume > "$dir/resume.log" 2>&1 || { cat "$dir/resume.log"; fail "the resumed run"; }
  grep -q "\[adversarial\] resuming at step" "$dir/resume.log" || fail "the resumed run did not continue adversarial training"
  same_results whole cut
  echo "kill: ok"
  ;;
*) fail "mode: rerun or kill" ;;
esac
