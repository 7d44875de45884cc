#!/usr/bin/env bash
# Steps per second of `gesturecl train` at the paper's sizes (configs/paper.toml: B = 32,
# T = 100, the full networks) on this machine's cores, one process with two PoCL threads against
# two MPI ranks with one thread each (the table of docs/mpi.md):
#   scripts/mpi_scaling.sh [build/gesturecl] [work folder]
# Every stage runs a few steps (the rate leaves out each stage's first step, which builds the
# kernels); the corpus is synthetic, 20 minutes in 600 s takes (a batch of 32 consecutive 5 s
# windows needs 160 s of one take).
set -euo pipefail
exe=$(realpath "${1:-build/gesturecl}")
work=${2:-$(mktemp -d)}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"
cat > "$work/paper_short.toml" <<'TOML'
# configs/paper.toml's sizes, a few steps of each stage
[data]
validation_segments = 2
[train]
log_every = 1000
checkpoint_every = 1000
[train.classifier]
steps = 8
validate_every = 1000
[train.pretrain]
steps = 8
history_every = 4
[train.phase_pretrain]
max_steps = 6
[train.motion_pretrain]
steps = 6
[train.adversarial]
steps = 10
TOML
[[ -e "$work/cache" ]] || {
  "$exe" synth -o "$work/corpus" --minutes 20 --seed 2 --take-seconds 600 >/dev/null
  "$exe" prepare "$work/corpus" -o "$work/cache" -c "$work/paper_short.toml" --joint-map synthetic >/dev/null
}
rm -rf "$work/one" "$work/two"
POCL_MAX_PTHREAD_COUNT=2 "$exe" train "$work/cache" -o "$work/one" -c "$work/paper_short.toml" > "$work/one.log"
"$here/../tests/mpi/run_mpi.sh" 2 "$exe" train "$work/cache" -o "$work/two" -c "$work/paper_short.toml" > "$work/two.log" 2>&1
/usr/bin/python3 - "$work/one/metrics.jsonl" "$work/two/metrics.jsonl" <<'PY'
import json, sys
def rates(path):  # stage -> steps/s over its steps 2..N
    by = {}
    for line in open(path):
        j = json.loads(line)
        if "wall_s" in j and "step" in j:
            by.setdefault(j["stage"], []).append((j["step"], j["wall_s"]))
    return {s: (v[-1][0] - v[0][0]) / (v[-1][1] - v[0][1]) for s, v in by.items() if len(v) >= 3}
one, two = rates(sys.argv[1]), rates(sys.argv[2])
print("| stage | 1 rank x 2 threads (steps/s) | 2 ranks x 1 thread (steps/s) | 2 ranks / 1 rank |")
print("|---|---|---|---|")
for s in one:
    if s in two:
        print(f"| {s} | {one[s]:.2f} | {two[s]:.2f} | {two[s] / one[s]:.2f} |")
PY
grep "rank 0:" "$work/two.log" || true
