# What the fault tests share (sourced, after `exe` is set): a scratch folder $dir removed at
# exit (background jobs killed), fail(), the skip without espeak-ng, and tiny_corpus: a tiny
# training config ($dir/tiny.toml) on the tiny networks of tests/train/tiny_networks.toml, a
# synthetic corpus ($dir/corpus) and its prepared cache ($dir/cache).
#   tiny_corpus PRETRAIN_STEPS ADVERSARIAL_STEPS MINUTES SEED
dir=$(mktemp -d)
trap 'kill -9 $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v espeak-ng >/dev/null || { echo "SKIP: espeak-ng is not installed"; exit 0; }

tiny_corpus() {
  local pretrain=$1 adversarial=$2 minutes=$3 seed=$4
  { cat "$(dirname "${BASH_SOURCE[0]}")/../train/tiny_networks.toml"; cat <<TOML
[train]
batch = 4
log_every = 10
checkpoint_every = 5
[train.classifier]
steps = 10
validate_every = 5
[train.pretrain]
steps = $pretrain
history_every = $(( pretrain / 3 > 10 ? pretrain / 3 : 10 ))
[train.phase_pretrain]
max_steps = 10
[train.motion_pretrain]
steps = 10
[train.adversarial]
steps = $adversarial
TOML
  } > "$dir/tiny.toml"
  "$exe" synth -o "$dir/corpus" --minutes "$minutes" --seed "$seed" --take-seconds 60 >/dev/null
  "$exe" prepare "$dir/corpus" -o "$dir/cache" -c "$dir/tiny.toml" --joint-map synthetic >/dev/null
}
