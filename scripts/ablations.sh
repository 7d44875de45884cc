#!/usr/bin/env bash
# The ablation study of the paper's Fig. 1 on the demo config: the full model, the model
# without the minibatch, without the displacement and without the motion discriminator, and
# MSE-only, each trained into its own run folder on one 10-minute synthetic corpus, each
# evaluated on its held-out windows (`gesturecl eval`), each generating for a 2-minute take no
# run has seen; then the Fig. 1 panels of that take (real and the five runs) and a table of the
# evaluation measures. About 15 minutes on 2 cores.
#   scripts/ablations.sh [OUT]     (default build/ablations; GESTURECL=path/to/gesturecl)
set -euo pipefail
cd "$(dirname "$0")/.."
g=${GESTURECL:-build/gesturecl}
out=${1:-build/ablations}
config=configs/demo.toml
mkdir -p "$out"
[[ -d $out/corpus ]] || "$g" synth -o "$out/corpus" --minutes 10 --seed 1
[[ -d $out/heldout ]] || "$g" synth -o "$out/heldout" --minutes 2 --take-seconds 120 --seed 99
[[ -f $out/cache/dataset.json ]] || "$g" prepare "$out/corpus" -o "$out/cache" -c $config --joint-map synthetic
[[ -f $out/heldout_cache/dataset.json ]] || "$g" prepare "$out/heldout" -o "$out/heldout_cache" -c $config --joint-map synthetic
declare -A flags=([full]="" [no_minibatch]="--without minibatch" [no_displacement]="--without displacement"
                  [no_motion]="--without motion" [mse_only]="--mse-only")
runs=(full no_minibatch no_displacement no_motion mse_only)
for run in "${runs[@]}"; do
  echo "ablations: $run (${flags[$run]:-the whole model})"
  rm -rf "${out:?}/$run"
  # shellcheck disable=SC2086
  "$g" train "$out/cache" -o "$out/$run" -c $config ${flags[$run]} > "$out/$run.train.log"
  "$g" eval "$out/$run" --json "$out/$run/eval.json" > "$out/$run.eval.log"
  "$g" generate "$out/$run" "$out/heldout/synth_001.wav" -o "$out/$run/heldout.csv" --fps 20 > /dev/null
done
specs=()
for run in "${runs[@]}"; do specs+=("$run=$out/$run/heldout.csv"); done
/usr/bin/python3 scripts/plots.py fig1 "$out/heldout_cache/takes/synth_001.safetensors" "$out/fig1.png" "${specs[@]}"
/usr/bin/python3 - "$out" "${runs[@]}" > "$out/ablations.md" <<'PY'
import json, sys
out, runs = sys.argv[1], sys.argv[2:]
rows = [
    ("spread ratio, arms (generated / real)", lambda r: r["motion"]["spread_ratio_arms"], "%.2f"),
    ("wrist speed, generated / real (cm/s)", lambda r: "%.0f / %.0f" % (r["motion"]["wrist_speed_mean_cm_s"]["generated"],
                                                                          r["motion"]["wrist_speed_mean_cm_s"]["real"]), "%s"),
    ("wrist speed Hellinger", lambda r: r["motion"]["wrist_speed_cm_s"]["hellinger"], "%.3f"),
    ("wrist acceleration Hellinger", lambda r: r["motion"]["wrist_acceleration_cm_s2"]["hellinger"], "%.3f"),
    ("wrist jerk, generated / real (cm/s³)", lambda r: "%.0f / %.0f" % (r["motion"]["wrist_jerk_mean_cm_s3"]["generated"],
                                                                         r["motion"]["wrist_jerk_mean_cm_s3"]["real"]), "%s"),
    ("window jump, eq. 4 (cm²; real %.1f)" % 0, lambda r: r["motion"]["window_jump_cm2"]["generated"], "%.1f"),
    ("finger error, eq. 5 (cm²)", lambda r: r["motion"]["finger_error_cm2"], "%.1f"),
    ("phase share distance", lambda r: r["phases"]["share_distance"], "%.3f"),
    ("phase transition distance", lambda r: r["phases"]["transition_distance"], "%.3f"),
    ("kinematic Fréchet distance", lambda r: r["frechet"]["distance"], "%.1f"),
]
reports = {run: json.load(open(f"{out}/{run}/eval.json")) for run in runs}
real_jump = reports[runs[0]]["motion"]["window_jump_cm2"]["real"]
print("| measure | " + " | ".join(runs) + " |")
print("|---|" + "---|" * len(runs))
for name, get, fmt in rows:
    if name.startswith("window jump"):
        name = "window jump, eq. 4 (cm²; real %.1f)" % real_jump
    print(f"| {name} | " + " | ".join(fmt % get(reports[run]) for run in runs) + " |")
PY
cat "$out/ablations.md"
echo "ablations: the Fig. 1 panels in $out/fig1.png, the table in $out/ablations.md"
