#!/usr/bin/env bash
# Every program the host builds (the kernel files as the layers concatenate them) compiles with
# clang's -Wall -Wextra and no warning, in both register-tile forms, with and without fp64, fma
# and mad, the SIMT GEMM and the SIMT recurrent steps staged and direct: a driver's build log then carries only news, and
# `gesturecl --verbose` shows it.
# Skipped with a message where clang is missing.
#   tests/drivers/kernel_warnings_test.sh KERNELS_DIR
set -uo pipefail
dir=$1
command -v clang >/dev/null || { echo "SKIP: clang is not installed"; exit 0; }
programs=("batchnorm.cl" "dense.cl" "gemm.cl" "gemm_simt.cl" "loss.cl" "rnn.cl minibatch.cl" "optim.cl" "philox.cl dropout.cl"
          "reduce.cl" "rnn.cl gru.cl" "rnn.cl lstm.cl" "rnn.cl" "sequence.cl" "softmax.cl" "tensor.cl" "smoke.cl")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
bad=0
checked=0
for p in "${programs[@]}"; do
  (cd "$dir" && cat $p) > "$tmp/program.cl"
  for options in "-DGESTURECL_WIDE_VECTORS=1 -DGESTURECL_FMA=fma -DGESTURECL_HAS_FP64=1 -DGESTURECL_DEVICE_CPU=1 -DGESTURECL_NATIVE_PREFETCH=1 -DGEMM_SIMT_LOCAL=1 -DRNN_SIMT_LOCAL=1 -DRNN_SIMT_FWD_RPI=2 -DRNN_SIMT_BWD_RPI=4" \
                 "-DGESTURECL_WIDE_VECTORS=0 -DGESTURECL_FMA=mad -DGESTURECL_HAS_FP64=0 -DGESTURECL_DEVICE_GPU=1 -DGESTURECL_NATIVE_PREFETCH=0 -DGEMM_SIMT_LOCAL=0 -DBN_PER_ITEM=1 -DRNN_SIMT_LOCAL=0"; do
    # shellcheck disable=SC2086
    out=$(clang -x cl -cl-std=CL1.2 -Xclang -finclude-default-header -fsyntax-only -Wall -Wextra $options "$tmp/program.cl" 2>&1)
    checked=$((checked + 1))
    if [[ -n $out ]]; then
      echo "FAIL: $p ($options):"
      echo "$out" | head -20
      bad=$((bad + 1))
    fi
  done
done
echo "kernel_warnings_test: $checked builds of ${#programs[@]} programs, $bad with warnings or errors"
exit $((bad > 0))
