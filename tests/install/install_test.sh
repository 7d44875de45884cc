#!/usr/bin/env bash
# `cmake --install` into a temporary prefix, the prefix moved elsewhere (so nothing can lean on
# the paths of the build), then synth -> prepare -> train (tiny) -> generate -> view -> eval
# --plots run from a folder outside the source tree with the installed command only: it finds
# its configs, joint maps and scripts under PREFIX/share/gesturecl, which `devices --verbose`
# prints and this test checks.
#   tests/install/install_test.sh BUILD_DIR
set -euo pipefail
build=$1
here=$(cd "$(dirname "$0")" && pwd)
dir=$(mktemp -d)
trap '[[ -n ${KEEP:-} ]] || rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v espeak-ng >/dev/null || { echo "SKIP: espeak-ng is not installed"; exit 0; }

cmake --install "$build" --prefix "$dir/first" >"$dir/install.log" || { cat "$dir/install.log"; fail "cmake --install"; }
mv "$dir/first" "$dir/prefix"
prefix=$dir/prefix
exe=$prefix/bin/gesturecl
for f in bin/gesturecl share/gesturecl/configs/paper.toml share/gesturecl/configs/joint_maps/synthetic.toml \
         share/gesturecl/configs/joint_maps/genea2020.toml share/gesturecl/scripts/plots.py share/gesturecl/scripts/render.py \
         share/doc/gesturecl/README.md share/doc/gesturecl/docs/commands.md; do
  [[ -e $prefix/$f ]] || fail "the install lacks $f"
done

mkdir "$dir/work"
cd "$dir/work"
out=$("$exe" devices --verbose)
[[ $out == *"configs: $prefix/share/gesturecl/configs"* && $out == *"scripts: $prefix/share/gesturecl/scripts"* ]] ||
  fail "the installed gesturecl looks elsewhere: $out"

{ cat "$here/../train/tiny_networks.toml"; cat <<'TOML'
[train]
batch = 4
log_every = 10
checkpoint_every = 50
[train.classifier]
steps = 10
[train.pretrain]
steps = 20
history_every = 10
[train.phase_pretrain]
max_steps = 10
[train.motion_pretrain]
steps = 5
[train.adversarial]
steps = 10
TOML
} > tiny.toml
"$exe" synth -o corpus --minutes 0.5 --seed 5 --take-seconds 15 --quiet
# The joint map by name: only the installed configs/joint_maps/ has it (none beside tiny.toml).
"$exe" prepare corpus -o cache -c tiny.toml --joint-map synthetic --quiet
"$exe" train cache -o run -c tiny.toml --quiet
[[ -f run/model.safetensors ]] || fail "train wrote no model"
"$exe" generate run corpus/synth_001.wav -o g.bvh --quiet
"$exe" view g.bvh corpus/synth_001.bvh --audio corpus/synth_001.wav --joint-map synthetic -o v.html --quiet
[[ -s v.html ]] || fail "view wrote no page"
"$exe" eval run --split all --plots plots > eval.log || { cat eval.log; fail "eval --plots with the installed scripts"; }
for f in plots/eval.json plots/training_curves.png plots/velocity_histograms.png; do [[ -s $f ]] || fail "eval wrote no $f"; done
if [[ -x $prefix/libexec/gesturecl/gesturecl_bench ]]; then
  out=$("$exe" bench --benchmark_list_tests=true) || fail "bench from the prefix"
  [[ $out == *"lstm_forward"* ]] || fail "bench --benchmark_list_tests from the prefix: $out"
fi
echo "install_test: the installed command ran synth, prepare, train, generate, view and eval from $prefix"
