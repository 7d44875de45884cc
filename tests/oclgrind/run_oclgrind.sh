#!/usr/bin/env bash
# Runs a test binary on the oclgrind OpenCL simulator and fails when oclgrind logs any
# invalid memory access, data race or uninitialised read (oclgrind itself exits 0 on those).
#   tests/oclgrind/run_oclgrind.sh BINARY [ARGS...]
# The ICD loader sees only oclgrind, through a private vendors folder, so nothing system-wide
# changes and the selection GESTURECL_DEVICE=oclgrind must find it.
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 BINARY [ARGS...]" >&2; exit 2; }
icd=/usr/lib/oclgrind/liboclgrind-rt-icd.so
[ -e "$icd" ] || { echo "$0: $icd not found (install oclgrind)" >&2; exit 2; }

dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "$icd" > "$dir/oclgrind.icd"
export OCL_ICD_VENDORS="$dir"
# OCLGRIND_UNINITIALIZED=0 from the caller turns the uninitialised-value check off (one test
# does, for a kernel that check crashes on); bounds and data races are always checked.
export OCLGRIND_DATA_RACES=1 OCLGRIND_UNINITIALIZED="${OCLGRIND_UNINITIALIZED:-1}" OCLGRIND_LOG="$dir/oclgrind.log"
export GESTURECL_DEVICE=oclgrind
# The CPU kernel family unless a test asks for the other: oclgrind calls itself a GPU and would
# get the SIMT GEMM, whose local-memory staging it simulates 20-40 times slower (the layer
# suites took 436 s instead of 10); gemm_simt_oclgrind checks that shape on its own.
export GESTURECL_KERNEL_FAMILY="${GESTURECL_KERNEL_FAMILY:-cpu}"

# The command's own status (PIPESTATUS right after the pipeline: an `|| status=$?` would
# replace it with that assignment's 0, and a failing command would pass).
set +e
"$@" 2>&1 | tee "$dir/output"
status=${PIPESTATUS[0]}
set -e
# A gtest filter that matches nothing would pass silently.
if grep -q "Running 0 tests" "$dir/output"; then
  echo "no test ran under oclgrind (filter matches nothing?)" >&2
  exit 1
fi
if [ -s "$dir/oclgrind.log" ]; then
  echo "oclgrind reported errors:" >&2
  head -c 20000 "$dir/oclgrind.log" >&2
  exit 1
fi
exit "$status"
