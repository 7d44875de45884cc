#!/usr/bin/env bash
# `gesturecl tune` end to end: it writes a tuning file (to -o, or the device's file in the
# tuning folder), `devices` says which file the commands use, the commands run with it, and a
# bad file or one made on another device fails every command with the file named.
#   tests/cli/tune_test.sh path/to/gesturecl
set -euo pipefail
exe=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
export GESTURECL_CACHE_DIR="$dir/cache"
unset GESTURECL_TUNING GESTURECL_KERNEL_FAMILY GESTURECL_REGISTER_TILE

# No file yet: the defaults, and where tune would write.
out=$("$exe" devices | grep "^tuning:")
[[ $out == "tuning: none (no file at $dir/cache/tuning/"*".json; gesturecl tune writes one): defaults" ]] ||
  fail "devices without a tuning file: '$out'"

# tune -o FILE: the report, the file, and how to use it.
out=$("$exe" --quiet tune --quick --family gru -o "$dir/t.json")
[[ $out == *"chosen: "* && $out == *"tune: wrote $dir/t.json ("*"gru.steps="* ]] || fail "tune -o: $out"
/usr/bin/python3 - "$dir/t.json" <<'PY' || fail "the tuning file's contents"
import json, sys
doc = json.load(open(sys.argv[1]))
assert doc["gesturecl_tuning"] == 1, doc
assert set(doc["parameters"]) <= {"gru.register_tile", "gru.steps"} and "gru.steps" in doc["parameters"], doc["parameters"]
group = doc["tuned"]["groups"][0]
assert group["group"] == "gru" and len(group["candidates"]) == 4, group  # CPU shape x 2 tiles, SIMT shape, GEMM steps
assert sum(c["chosen"] for c in group["candidates"]) == 1 and any(c["default"] for c in group["candidates"])
assert all(len(c["seconds"]) == len(group["cases"]) for c in group["candidates"] if c["pass"])
PY
out=$(GESTURECL_TUNING="$dir/t.json" "$exe" devices)
[[ $out == *"tuning: $dir/t.json (GESTURECL_TUNING)"* && $out == *"tuned: "*"gru.steps="* ]] ||
  fail "devices with GESTURECL_TUNING: $out"
GESTURECL_TUNING="$dir/t.json" "$exe" --quiet conformance --quick --family gru --no-peer > "$dir/conf.txt" ||
  fail "conformance with the tuned file: $(cat "$dir/conf.txt")"

# tune without -o: the device's file, which devices then names and the commands use.
"$exe" --quiet tune --quick --family gru > "$dir/tune.txt"
file=$(ls "$dir"/cache/tuning/*.json)
[[ $(grep -c . <<< "$file") == 1 ]] || fail "one file in the tuning folder: $file"
out=$("$exe" devices)
[[ $out == *"tuning: $file"$'\n'* && $out == *"tuned: "*"gru.steps="* ]] || fail "devices with the device's file: $out"
out=$("$exe" --verbose smoke 2>&1)
[[ $out == *"[gesturecl] tuning: $file"* ]] || fail "--verbose names the tuning file: $out"

# A tune of another group keeps what the file holds for the first.
"$exe" --quiet tune --quick --family lstm > "$dir/tune2.txt"
out=$("$exe" devices | grep "^tuned:")
[[ $out == *"gru.steps="* && $out == *"lstm.steps="* ]] || fail "a second tune kept the first group: $out"

# A broken file: every command fails and names it; devices says so and exits 1.
echo '{"gesturecl_tuning": 1, "device": ' > "$file"
set +e
out=$("$exe" smoke 2>&1); status=$?
set -e
[[ $status == 1 && $out == *"gesturecl: error: $file: not JSON"* ]] || fail "a broken tuning file: $status $out"
set +e
out=$("$exe" devices 2>&1); status=$?
set -e
[[ $status == 1 && $out == *"tuning: error: $file: not JSON"* ]] || fail "devices with a broken tuning file: $status $out"
rm "$file"

# A file made on another device, named by GESTURECL_TUNING: refused with both devices named.
/usr/bin/python3 - "$dir/t.json" "$dir/other.json" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
doc["device"]["device"] = "another device"
json.dump(doc, open(sys.argv[2], "w"))
PY
set +e
out=$(GESTURECL_TUNING="$dir/other.json" "$exe" smoke 2>&1); status=$?
set -e
[[ $status == 1 && $out == *"$dir/other.json (GESTURECL_TUNING) was tuned on "*"another device"*"not on the selected"* ]] ||
  fail "a file of another device: $status $out"
# conformance's PoCL time peer is another device: a GESTURECL_TUNING file of the selected device
# is not forced on it (the peer takes its own file, if any).
if tests_rusticl=$(dirname "$0")/../drivers/run_rusticl.sh && [ -x "$tests_rusticl" ]; then
  set +e
  "$tests_rusticl" true > /dev/null 2>&1; have_rusticl=$?
  set -e
  if [ "$have_rusticl" == 0 ]; then
    "$tests_rusticl" "$exe" --quiet tune --quick --family batchnorm -o "$dir/rusticl.json" > /dev/null
    out=$(GESTURECL_TUNING="$dir/rusticl.json" "$tests_rusticl" "$exe" --quiet conformance --quick --family batchnorm 2>&1) ||
      fail "conformance on rusticl with its tuning file and PoCL as the peer: $out"
    [[ $out == *"batchnorm   pass"*"x"* ]] || fail "the peer's time column: $out"
  fi
fi
# tune -o onto it refuses to overwrite another device's file.
set +e
out=$("$exe" tune --quick --family gru -o "$dir/other.json" 2>&1); status=$?
set -e
[[ $status == 1 && $out == *"$dir/other.json was tuned on "*"another device"* ]] || fail "tune over another device's file: $status $out"

# Usage errors.
set +e
out=$("$exe" tune --family bilstm 2>&1); status=$?
set -e
[[ $status == 2 && $out == *"--family"* ]] || fail "an unknown group: $status $out"
set +e
out=$(GESTURECL_KERNEL_FAMILY=simt "$exe" tune --quick 2>&1); status=$?
set -e
[[ $status == 1 && $out == *"GESTURECL_KERNEL_FAMILY is set (simt)"* ]] || fail "tune under a forced family: $status $out"
echo "tune_test: ok"
