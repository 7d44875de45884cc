#!/usr/bin/env bash
# The kill soak: `train` on a tiny config killed with SIGKILL at random moments over its whole
# schedule and resumed each time with --resume; every time the schedule completes, its files
# (every stage result, history snapshot and the model, config.toml, dataset.txt) are byte-
# identical to an uninterrupted run's, and the killed run is started again from nothing until
# the count is reached. Half the kills land at a random moment in time; half inside a write:
# GESTURECL_FAULT=kill:N:before|after (backend/fault.hpp) dies at the N-th commit of a file
# written atomically, its bytes complete and not yet renamed, or just renamed (a checkpoint,
# a history snapshot, a stage result before resume.safetensors goes, the model).
#   tests/faults/kill_soak.sh path/to/gesturecl [kills]   (default 30; the suite runs fewer)
set -euo pipefail
exe=$1
kills=${2:-30}
# shellcheck source=tests/faults/tiny_run.sh
source "$(dirname "$0")/tiny_run.sh"
tiny_corpus 30 30 1 3
digest() { (cd "$1" && md5sum ./*.safetensors history/*.safetensors config.toml dataset.txt); }
t0=$(date +%s%N)
GESTURECL_FAULT=count "$exe" train "$dir/cache" -o "$dir/whole" -c "$dir/tiny.toml" >/dev/null 2>"$dir/counts"
ms=$(( ($(date +%s%N) - t0) / 1000000 ))
commits=$(sed -n 's/.*GESTURECL_FAULT commits=\([0-9]*\).*/\1/p' "$dir/counts")
[[ ${commits:-0} -gt 10 ]] || fail "the uninterrupted run committed ${commits:-no} files"
digest "$dir/whole" > "$dir/whole.md5"
echo "uninterrupted: $ms ms, $commits files committed"

# The seed of the kill points: a new one each run (printed; GESTURECL_SOAK_SEED repeats one).
seed=${GESTURECL_SOAK_SEED:-$(( $(date +%s%N) / 1000 % 1000000 ))}
echo "kill points from seed $seed (GESTURECL_SOAK_SEED=$seed repeats the in-write ones)"
RANDOM=$seed
done_kills=0 cycles=0 starts=0 in_writes=0 last_cycle_start=0
run="$dir/cut"
while (( done_kills < kills )); do
  resume=()
  [[ -d $run ]] && resume=(--resume)
  starts=$((starts + 1))
  if (( done_kills % 2 == 0 )); then
    # Inside a write: the N-th commit of this process (a resumed run commits fewer files).
    when=$([[ $((RANDOM % 2)) == 0 ]] && echo before || echo after)
    spec="kill:$(( 1 + RANDOM % (commits / 2) )):$when"
    status=0
    # (The braces keep bash's "Killed" report out of the test's output.)
    { GESTURECL_FAULT=$spec "$exe" train "$dir/cache" -o "$run" -c "$dir/tiny.toml" "${resume[@]}" \
      >"$dir/run.log" 2>&1 || status=$?; } 2>/dev/null
    echo "start $starts: ${resume[*]:-fresh} $spec -> $status" >> "$dir/kills.log"
    if [[ $status == 137 ]]; then
      done_kills=$((done_kills + 1)); in_writes=$((in_writes + 1))
      continue
    fi
  else
    "$exe" train "$dir/cache" -o "$run" -c "$dir/tiny.toml" "${resume[@]}" >"$dir/run.log" 2>&1 &
    pid=$!
    sleep "$(awk -v r=$RANDOM -v ms="$ms" 'BEGIN { printf "%.3f", (r % 1000) / 1000 * ms / 1000 }')"
    stage=$(tail -1 "$run/metrics.jsonl" 2>/dev/null | sed -E 's/.*"stage":"([a-z_]*)".*"step":([0-9]+).*/\1 \2/' || true)
    if kill -9 "$pid" 2>/dev/null; then
      echo "start $starts: ${resume[*]:-fresh} killed at about ${stage:-the start}" >> "$dir/kills.log"
      wait "$pid" 2>/dev/null || true
      done_kills=$((done_kills + 1))
      continue
    fi
    status=0
    wait "$pid" || status=$?
  fi
  # The run got to its end before the kill: it must have finished cleanly, with the bits.
  [[ $status == 0 ]] || fail "a resumed run failed ($status): $(tail -5 "$dir/run.log")"
  digest "$run" | diff - "$dir/whole.md5" >"$dir/diff.txt" ||
    fail "after $done_kills kills the files differ from the uninterrupted run's: $(grep '^<' "$dir/diff.txt" | awk '{print $3}' | tr '\n' ' ')
the kills of this schedule: $(sed -n "/^start $((last_cycle_start + 1)):/,\$p" "$dir/kills.log")"
  last_cycle_start=$starts
  cp -r "$run" "$dir/kept_cycle" 2>/dev/null || true
  cycles=$((cycles + 1))
  rm -rf "$run"
done
# The last cycle, resumed to its end.
status=0
"$exe" train "$dir/cache" -o "$run" -c "$dir/tiny.toml" --resume >"$dir/run.log" 2>&1 || status=$?
[[ $status == 0 ]] || fail "the last resume failed ($status): $(tail -5 "$dir/run.log")"
digest "$run" | diff - "$dir/whole.md5" >/dev/null || fail "after the last resume the files differ from the uninterrupted run's"
cycles=$((cycles + 1))
[[ -z $(find "$run" -name '*.tmp') ]] || fail "a finished run keeps $(find "$run" -name '*.tmp')"
echo "PASS: $done_kills kills ($in_writes inside a write), $starts starts, $cycles complete schedules, each byte-identical"
