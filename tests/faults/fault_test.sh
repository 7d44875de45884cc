#!/usr/bin/env bash
# Faults injected into the backend (GESTURECL_FAULT, backend/fault.hpp) while a tiny `train`,
# `generate` and `conformance --quick` run. For every OpenCL call made to fail (clEnqueue-
# NDRangeKernel, clEnqueueReadBuffer, clEnqueueWriteBuffer, clCreateBuffer, clBuildProgram with
# CL_OUT_OF_RESOURCES, CL_MEM_OBJECT_ALLOCATION_FAILURE or CL_OUT_OF_HOST_MEMORY) at N spread
# over the whole run: exit status 1, one line of error naming the call and the error, no
# PATH.tmp left, every checkpoint in the folder loads (inspect), and --resume finishes with
# the bits of an undisturbed run. For a NaN written into a kernel's output (nan:N): the run
# stops naming stage, step and the loss or tensor (or, where nothing read the spoiled buffer
# again, finishes with the undisturbed bits), and --resume gives the undisturbed bits; a NaN
# in a weight gradient names the network and tensor. generate keeps a file already at its -o;
# conformance reports the failing family with the call.
#   tests/faults/fault_test.sh path/to/gesturecl [points]   (points: train faults, default 12)
set -euo pipefail
exe=$1
points=${2:-12}
# shellcheck source=tests/faults/tiny_run.sh
source "$(dirname "$0")/tiny_run.sh"
tiny_corpus 20 20 1 3
"$exe" train "$dir/cache" -o "$dir/whole" -c "$dir/tiny.toml" >/dev/null
digest() { (cd "$1" && md5sum ./*.safetensors history/*.safetensors); }
digest "$dir/whole" > "$dir/whole.md5"

# How many calls of each name and launches a run makes: the sweep spreads its N over them.
count_of() {  # count_of NAME COUNTS-FILE
  local n
  n=$(tr ' ' '\n' < "$2" | sed -n "s/^$1=//p")
  echo "${n:-0}"
}
GESTURECL_FAULT=count "$exe" train "$dir/cache" -o "$dir/counted" -c "$dir/tiny.toml" >/dev/null 2>"$dir/train.counts"
launches=$(tr ' ' '\n' < "$dir/train.counts" | sed -n 's/^launch:[a-z_0-9]*=//p' | paste -sd+ | bc)
[[ $launches -gt 1000 ]] || fail "the counted run made $launches launches"

# The error lines of a failed command: what it printed to stderr but the fault notes and
# conformance's progress lines.
errors() { grep -v -e '^\[gesturecl\] GESTURECL_FAULT' -e '^conformance: ' "$1" || true; }
one_error_line() {  # one_error_line STDERR-FILE WORDS...
  local file=$1; shift
  local lines
  lines=$(errors "$file")
  [[ $(printf '%s\n' "$lines" | grep -c .) == 1 ]] || fail "not one line of error: $lines"
  [[ $lines == "gesturecl: error: "* ]] || fail "not an error line: $lines"
  for w in "$@"; do [[ $lines == *"$w"* ]] || fail "the error does not name '$w': $lines"; done
}
no_leftovers() {  # no PATH.tmp, and every checkpoint loads
  local d=$1
  [[ -z $(find "$d" -name '*.tmp' -o -name '*.partial-*') ]] || fail "left behind in $d: $(find "$d" -name '*.tmp')"
  for f in $(find "$d" -name '*.safetensors'); do
    "$exe" inspect "$f" >/dev/null 2>&1 || fail "$f does not load after the fault"
  done
}
resume_same_bits() {
  local d=$1 what=$2
  "$exe" train "$dir/cache" -o "$d" -c "$dir/tiny.toml" --resume >"$d.resume.log" 2>&1 ||
    fail "--resume after $what failed: $(tail -3 "$d.resume.log")"
  digest "$d" | diff -q - "$dir/whole.md5" >/dev/null || fail "after $what and --resume the files differ from an undisturbed run"
}

calls=(clEnqueueNDRangeKernel clEnqueueReadBuffer clEnqueueWriteBuffer clCreateBuffer clBuildProgram)
errs=(CL_OUT_OF_RESOURCES CL_MEM_OBJECT_ALLOCATION_FAILURE CL_OUT_OF_HOST_MEMORY)
RANDOM=41
for i in $(seq 1 "$points"); do
  call=${calls[$(( (i - 1) % ${#calls[@]} ))]}
  err=${errs[$(( (i - 1) % ${#errs[@]} ))]}
  total=$(count_of "$call" "$dir/train.counts")
  [[ $total -gt 0 ]] || fail "the counted run made no $call"
  # N spread over the run: the i-th of `points` slices, at a random place within it.
  n=$(( 1 + (total * (i - 1)) / points + RANDOM % (total / points + 1) ))
  (( n > total )) && n=$total
  d="$dir/train_$i"
  if GESTURECL_FAULT=$call:$n:$err "$exe" train "$dir/cache" -o "$d" -c "$dir/tiny.toml" >"$d.out" 2>"$d.err"; then
    fail "train with $call:$n:$err succeeded"
  fi
  one_error_line "$d.err" "$call" "$err" "injected"
  [[ ! -e "$d/model.safetensors" ]] || fail "a model after $call:$n:$err"
  no_leftovers "$d"
  resume_same_bits "$d" "$call:$n:$err"
  echo "train $call:$n:$err: $(errors "$d.err" | cut -c1-160)"
done

# NaN into the output of the N-th launch of any kernel, over the whole run.
nan_points=$(( points / 2 ))
for i in $(seq 1 "$nan_points"); do
  n=$(( 1 + (launches * (i - 1)) / nan_points + RANDOM % (launches / nan_points + 1) ))
  d="$dir/nan_$i"
  if GESTURECL_FAULT=nan:$n "$exe" train "$dir/cache" -o "$d" -c "$dir/tiny.toml" >"$d.out" 2>"$d.err"; then
    # Nothing read the spoiled buffer again (a scratch later overwritten): the run is unchanged.
    digest "$d" | diff -q - "$dir/whole.md5" >/dev/null || fail "nan:$n went unnoticed and changed the result"
    echo "train nan:$n: no effect (the buffer was written again before it was read)"
    continue
  fi
  one_error_line "$d.err" "stage " ", step "
  errors "$d.err" | grep -Eq "is (-)?nan|gradient of the .* is not finite|not a finite number" ||
    fail "nan:$n: the error names no loss, gradient or tensor: $(errors "$d.err")"
  [[ ! -e "$d/model.safetensors" ]] || fail "a model after nan:$n"
  no_leftovers "$d"
  resume_same_bits "$d" "nan:$n"
  echo "train nan:$n: $(errors "$d.err" | cut -c1-160)"
done
# A NaN in a parameter's gradient (sum_rows forms a dense layer's bias gradient) is named by
# network and tensor.
d="$dir/nan_grad"
if GESTURECL_FAULT=nan:3:sum_rows "$exe" train "$dir/cache" -o "$d" -c "$dir/tiny.toml" >"$d.out" 2>"$d.err"; then
  fail "a NaN in a bias gradient went unnoticed"
fi
one_error_line "$d.err" "stage " ", step " "the gradient of the " "is not finite"
no_leftovers "$d"
resume_same_bits "$d" "nan:3:sum_rows"

# generate: the fault ends in one line, and the file already at -o is kept.
GESTURECL_FAULT=count "$exe" generate "$dir/whole" "$dir/corpus/synth_001.wav" -o "$dir/g.csv" >/dev/null 2>"$dir/gen.counts"
for spec in "clEnqueueNDRangeKernel:$(( $(count_of clEnqueueNDRangeKernel "$dir/gen.counts") / 2 )):CL_OUT_OF_RESOURCES" \
            "clCreateBuffer:$(( $(count_of clCreateBuffer "$dir/gen.counts") - 1 )):CL_MEM_OBJECT_ALLOCATION_FAILURE" \
            "clEnqueueReadBuffer:1:CL_OUT_OF_HOST_MEMORY" "clBuildProgram:2:CL_OUT_OF_HOST_MEMORY" \
            "nan:$(( $(count_of clEnqueueNDRangeKernel "$dir/gen.counts") * 3 / 4 ))"; do
  echo "a file of the user's" > "$dir/out.csv"
  if GESTURECL_FAULT=$spec "$exe" generate "$dir/whole" "$dir/corpus/synth_001.wav" -o "$dir/out.csv" >/dev/null 2>"$dir/gen.err"; then
    fail "generate with $spec succeeded"
  fi
  if [[ $spec == nan:* ]]; then one_error_line "$dir/gen.err" "not a finite number" "nothing written"
  else one_error_line "$dir/gen.err" "${spec%%:*}" "${spec##*:}"; fi
  [[ $(cat "$dir/out.csv") == "a file of the user's" ]] || fail "generate with $spec changed the file at -o"
  [[ -z $(find "$dir" -maxdepth 1 -name 'out.csv*.tmp') ]] || fail "generate with $spec left a temporary file"
  echo "generate $spec: $(errors "$dir/gen.err" | cut -c1-160)"
done

# conformance --quick: the family whose call failed is reported with the call and the error.
GESTURECL_FAULT=count "$exe" conformance --quick --no-peer >/dev/null 2>"$dir/conf.counts"
total=$(count_of clEnqueueNDRangeKernel "$dir/conf.counts")
for n in 1 $(( total / 3 )) $(( total - 1 )); do
  if GESTURECL_FAULT=clEnqueueNDRangeKernel:$n:CL_OUT_OF_RESOURCES "$exe" conformance --quick --no-peer >"$dir/conf.out" 2>"$dir/conf.err"; then
    fail "conformance with clEnqueueNDRangeKernel:$n passed: $(cat "$dir/conf.out")"
  fi
  if grep -q "FAIL" "$dir/conf.out"; then
    grep -q "first failure: .*clEnqueueNDRangeKernel: CL_OUT_OF_RESOURCES" "$dir/conf.out" ||
      fail "conformance did not name the failed call: $(cat "$dir/conf.out")"
  else  # before the first family (the device's timestamp probe): the command's one error line
    one_error_line "$dir/conf.err" clEnqueueNDRangeKernel CL_OUT_OF_RESOURCES
  fi
done
GESTURECL_FAULT=count "$exe" conformance --quick --no-peer --family gemm >/dev/null 2>"$dir/gemm.counts"
if GESTURECL_FAULT=nan:$(( $(count_of launch:gemm_nn "$dir/gemm.counts") / 2 )):gemm_nn "$exe" conformance --quick --no-peer --family gemm \
    >"$dir/conf.out" 2>"$dir/conf.err"; then
  fail "conformance passed a GEMM whose output was NaN"
fi
echo "conformance: every injected fault reported"
# A spec the backend cannot read is refused before any work.
if out=$(GESTURECL_FAULT=clFinish:x:CL_OUT_OF_RESOURCES "$exe" devices 2>&1); then fail "a bad GESTURECL_FAULT was accepted"; fi
[[ $out == *"GESTURECL_FAULT='clFinish:x:CL_OUT_OF_RESOURCES': 'x' is not a count from 1"* ]] || fail "bad spec: $out"
echo "PASS: $points train faults, $nan_points NaNs, generate and conformance"
