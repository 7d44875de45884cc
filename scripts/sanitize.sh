#!/usr/bin/env bash
# The sanitizer pass: builds the tests of the given ctest labels (default data, networks, app)
# with AddressSanitizer and UndefinedBehaviorSanitizer into build-asan/ (-O1, line tables), and
# runs them; any sanitizer report aborts its test and fails the pass. PoCL's own allocations
# would be reported as leaks at exit, so leak detection is off (ASAN_OPTIONS below).
#   scripts/sanitize.sh                      the data, networks and app labels (what .ci/run runs)
#   scripts/sanitize.sh 'data|networks'      other labels (a ctest -L regular expression)
#   scripts/sanitize.sh ''                   every test (about 3x the time of the plain suite)
set -euo pipefail
cd "$(dirname "$0")/.."
labels=${1-data|networks|app}
build=${GESTURECL_SANITIZE_BUILD:-build-asan}
jobs=$(nproc)
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
    -DGESTURECL_SANITIZE=address,undefined -DGESTURECL_BUILD_BENCH=OFF >/dev/null
fi
if [ -z "$labels" ]; then
  cmake --build "$build" -j "$jobs"
else
  # Only what those labels run: the command and the test binaries that carry the labels.
  targets=(gesturecl)
  while read -r target label; do
    [[ $label =~ ^($labels)$ ]] && targets+=("$target")
  done < <(sed -nE 's/^gesturecl_add_test\(([a-z_]+) SOURCES [^)]* LABELS "?([a-z]+).*/\1 \2/p' tests/CMakeLists.txt)
  cmake --build "$build" -j "$jobs" --target "${targets[@]}"
fi
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
start=$(date +%s)
ctest --test-dir "$build" ${labels:+-L "$labels"} --output-on-failure -j "$jobs"
echo "sanitize: the '${labels:-all}' tests passed under AddressSanitizer and UndefinedBehaviorSanitizer in $(($(date +%s) - start)) s"
