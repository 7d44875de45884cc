#!/usr/bin/env bash
# The ablation study of the paper's Fig. 1: the full model, the model without the minibatch,
# without the displacement and without the motion discriminator, and MSE-only, each trained into
# its own run folder on one 10-minute synthetic corpus for each seed, each evaluated on held-out
# synthetic takes no run has seen (`gesturecl eval --data HELDOUT --split all`: the output view,
# whole takes through generate's path at 100 fps, and the window view), each generating one
# held-out take; then the Fig. 1 panels of that take (real and the runs of the first seed) and
# a table of the medians over the seeds. About 2 minutes per run on 2 cores with configs/demo.toml.
#   scripts/ablations.sh [OUT]     (default build/ablations)
# Environment: GESTURECL (path to gesturecl), CONFIG (default configs/demo.toml), SEEDS (default
# "1 2 3", the [model] seed of each run), RUNS (default all five, by the names above), MINUTES
# and TAKE_SECONDS (the corpus: default 10 and 60; configs/mid.toml needs 30 and 120),
# HELDOUT_MINUTES (default 3, in takes of TAKE_SECONDS).
set -euo pipefail
cd "$(dirname "$0")/.."
g=${GESTURECL:-build/gesturecl}
out=${1:-build/ablations}
config=${CONFIG:-configs/demo.toml}
read -r -a seeds <<< "${SEEDS:-1 2 3}"
read -r -a runs <<< "${RUNS:-full no_minibatch no_displacement no_motion mse_only}"
mkdir -p "$out"
minutes=${MINUTES:-10}
take=${TAKE_SECONDS:-60}
[[ -d $out/corpus ]] || "$g" synth -o "$out/corpus" --minutes "$minutes" --take-seconds "$take" --seed 1
[[ -d $out/heldout ]] || "$g" synth -o "$out/heldout" --minutes "${HELDOUT_MINUTES:-3}" --take-seconds "$take" --seed 99
[[ -f $out/cache/dataset.json ]] || "$g" prepare "$out/corpus" -o "$out/cache" -c "$config" --joint-map synthetic
[[ -f $out/heldout_cache/dataset.json ]] || "$g" prepare "$out/heldout" -o "$out/heldout_cache" -c "$config" --joint-map synthetic
declare -A flags=([full]="" [no_minibatch]="--without minibatch" [no_displacement]="--without displacement"
                  [no_motion]="--without motion" [mse_only]="--mse-only")
for seed in "${seeds[@]}"; do
  # The config with its seed: the file as it is, [model] seed replaced.
  /usr/bin/python3 - "$config" "$seed" > "$out/config_seed$seed.toml" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
text = re.sub(r"(?m)^seed\s*=.*\n", "", text)
if re.search(r"(?m)^\[model\]", text):
    text = re.sub(r"(?m)^\[model\]\n", "[model]\nseed = %s\n" % sys.argv[2], text, count=1)
else:
    text = "[model]\nseed = %s\n\n" % sys.argv[2] + text
sys.stdout.write(text)
PY
  for run in "${runs[@]}"; do
    dir=$out/${run}_seed$seed
    echo "ablations: $run, seed $seed (${flags[$run]:-the whole model})"
    rm -rf "${dir:?}"
    # shellcheck disable=SC2086
    "$g" train "$out/cache" -o "$dir" -c "$out/config_seed$seed.toml" ${flags[$run]} > "$dir.train.log"
    "$g" eval "$dir" --data "$out/heldout_cache" --split all --json "$dir/eval.json" > "$dir.eval.log"
    "$g" generate "$dir" "$out/heldout/synth_001.wav" -o "$dir/heldout.csv" > /dev/null
  done
done
specs=()
for run in "${runs[@]}"; do specs+=("$run=$out/${run}_seed${seeds[0]}/heldout.csv"); done
/usr/bin/python3 scripts/plots.py fig1 "$out/heldout_cache/takes/synth_001.safetensors" "$out/fig1.png" "${specs[@]}"
/usr/bin/python3 scripts/ablations_table.py "$out" "${#seeds[@]}" "${seeds[@]}" "${runs[@]}" > "$out/ablations.md"
cat "$out/ablations.md"
echo "ablations: the Fig. 1 panels in $out/fig1.png, the table in $out/ablations.md"
