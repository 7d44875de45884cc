#!/usr/bin/env bash
# Runs a command on Mesa's rusticl (llvmpipe, the CPU), the second OpenCL driver the project is
# checked on:
#   tests/drivers/run_rusticl.sh COMMAND [ARGS...]
# The ICD loader sees rusticl and PoCL only, through a private vendors folder made here (no
# system-wide change), RUSTICL_ENABLE=llvmpipe exposes llvmpipe, and GESTURECL_DEVICE=rusticl
# selects it (PoCL stays visible as the conformance command's time peer). Exits 77 (ctest's
# skip code here) when rusticl is not installed.
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 COMMAND [ARGS...]" >&2; exit 2; }
rusticl=""
for candidate in /usr/lib/x86_64-linux-gnu/libRusticlOpenCL.so.1 /usr/lib/*/libRusticlOpenCL.so.1 \
                 /usr/lib/libRusticlOpenCL.so.1; do
  if [ -e "$candidate" ]; then rusticl=$candidate; break; fi
done
[ -n "$rusticl" ] || { echo "$0: rusticl (mesa-opencl-icd) is not installed: skipped" >&2; exit 77; }

dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "$rusticl" > "$dir/rusticl.icd"
for pocl in /etc/OpenCL/vendors/pocl.icd; do
  [ -e "$pocl" ] && cp "$pocl" "$dir/pocl.icd"
done
export OCL_ICD_VENDORS="$dir" RUSTICL_ENABLE=llvmpipe GESTURECL_DEVICE=rusticl
# Mesa caches what llvmpipe compiles only where the cache folder's parent exists: a
# MESA_SHADER_CACHE_DIR under a missing folder turns the cache off without a word, and every
# test compiles its kernels anew (the label's suites then ran past their 600 s limits).
if [ -n "${MESA_SHADER_CACHE_DIR:-}" ]; then mkdir -p "$MESA_SHADER_CACHE_DIR"; fi
# The command's own status (PIPESTATUS right after the pipeline: an `|| status=$?` would
# replace it with that assignment's 0, and a failing command would pass).
set +e
"$@" 2>&1 | tee "$dir/output"
status=${PIPESTATUS[0]}
set -e
if grep -q "Running 0 tests" "$dir/output"; then
  echo "no test ran on rusticl (filter matches nothing?)" >&2
  exit 1
fi
exit "$status"
