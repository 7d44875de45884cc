#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang with AddressSanitizer and UndefinedBehaviorSanitizer)
# into build-fuzz/, seeds each from the project's own files, and runs each for a number of
# executions (or seconds) on all cores, reporting per target the executions done and whether
# anything was found. A finding (a crash, a sanitizer report, a hang, a blow-up) is saved as
# build-fuzz/findings/TARGET/crash-* and fails the script; make it a case of
# tests/hostile_input_test.cpp.
#   scripts/fuzz.sh                       1,000,000 executions per target
#   scripts/fuzz.sh --runs N              N executions per target
#   scripts/fuzz.sh --seconds S           S seconds per target instead
#   scripts/fuzz.sh --short               60 seconds per target (what .ci/run runs)
#   scripts/fuzz.sh --targets "bvh ..."   a subset (audio motion phases safetensors config dataset)
# Every run starts from the committed corpus, fuzz/corpus/TARGET/ (inputs earlier runs found
# that reach new code, merged small with -merge=1, each at most 16 kB), besides the generated seeds;
# scripts/fuzz.sh --save-corpus merges what this run found back into it.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=1000000 seconds="" targets="audio motion phases safetensors config dataset" jobs=$(nproc) save=""
while (($#)); do
  case $1 in
    --runs) runs=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --short) seconds=60; shift ;;
    --save-corpus) save=1; shift ;;
    --targets) targets=$2; shift 2 ;;
    *) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
build=build-fuzz
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGESTURECL_BUILD_FUZZ=ON \
    -DGESTURECL_SANITIZE=address,undefined -DGESTURECL_BUILD_TESTS=OFF -DGESTURECL_BUILD_BENCH=OFF >/dev/null
fi
# shellcheck disable=SC2046
cmake --build "$build" -j "$jobs" --target $(for t in $targets; do printf 'fuzz_%s ' "$t"; done) >/dev/null

# Seeds: the project's own generated files and the test data it reads.
seeds=$build/seeds
if [ ! -d "$seeds/done" ]; then
  rm -rf "$seeds"; mkdir -p "$seeds"/{audio,motion,phases,safetensors,config,dataset}
  tmp=$(mktemp -d)
  gesturecl=build/gesturecl
  [ -x "$gesturecl" ] || { echo "fuzz.sh: build gesturecl first (make build): the seeds come from it" >&2; exit 1; }
  "$gesturecl" synth -o "$tmp/corpus" --minutes 0.1 --seed 3 --take-seconds 6 >/dev/null
  "$gesturecl" prepare "$tmp/corpus" -o "$tmp/cache" >/dev/null
  printf '[generator]\ndense = 8\ngru = 8\n[minibatch_discriminator]\nkernels = 2\n[model]\nframes = 10\n' > "$tmp/tiny.toml"
  "$gesturecl" init -o "$tmp/init.safetensors" -c "$tmp/tiny.toml" >/dev/null
  # Audio: the synthetic take cut to 1 s (16-bit PCM), and short real recordings.
  head -c 32044 "$tmp/corpus/synth_001.wav" > "$seeds/audio/synth.wav"
  for f in /usr/share/sounds/alsa/Front_Left.wav /usr/share/pocketsphinx/test/data/cards/001.wav; do
    [ -f "$f" ] && head -c 20000 "$f" > "$seeds/audio/$(basename "$f")"
  done
  # Motion: a short synthetic BVH (first byte 0: .bvh) and assimp's FBX models (1: .fbx).
  awk '/^Frames:/{print "Frames: 3"; next} /^Frame Time/{print; n=0; body=1; next} body{if (n++ < 3) print; next} {print}' \
    "$tmp/corpus/synth_001.bvh" > "$tmp/short.bvh"
  { printf '\0'; cat "$tmp/short.bvh"; } > "$seeds/motion/synth.bvh"
  for f in /usr/share/assimp/models/FBX/*.fbx; do
    [ -f "$f" ] && [ "$(stat -c %s "$f")" -lt 200000 ] && { printf '\1'; cat "$f"; } > "$seeds/motion/$(basename "$f")"
  done
  # Phases: TSV (first byte 0), ELAN (1), ANVIL (2).
  { printf '\0'; head -20 "$tmp/corpus/synth_001.tsv"; } > "$seeds/phases/synth.tsv"
  { printf '\1'; cat <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<ANNOTATION_DOCUMENT><TIME_ORDER><TIME_SLOT TIME_SLOT_ID="ts1" TIME_VALUE="500"/><TIME_SLOT TIME_SLOT_ID="ts2" TIME_VALUE="1250"/></TIME_ORDER>
<TIER TIER_ID="phases"><ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a1" TIME_SLOT_REF1="ts1" TIME_SLOT_REF2="ts2"><ANNOTATION_VALUE>stroke</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION></TIER></ANNOTATION_DOCUMENT>
XML
  } > "$seeds/phases/elan.eaf"
  { printf '\2'; cat <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<annotation><body><track name="phase"><el index="0" start="0.5" end="1.25"><attribute name="phase">stroke</attribute></el>
<el index="1" start="1.25" end="2.0"><attribute name="phase">hold</attribute></el></track></body></annotation>
XML
  } > "$seeds/phases/anvil.anvil"
  cp "$tmp/init.safetensors" "$seeds/safetensors/"
  cp "$tmp/cache/takes/"*.safetensors "$seeds/safetensors/"
  for f in configs/*.toml; do { printf '\0'; cat "$f"; } > "$seeds/config/$(basename "$f")"; done
  for f in configs/joint_maps/*.toml; do { printf '\1'; cat "$f"; } > "$seeds/config/map_$(basename "$f")"; done
  cp "$tmp/cache/dataset.json" "$seeds/dataset/"
  mkdir -p "$build/take"; cp "$tmp/cache/takes/synth_001.safetensors" "$build/take/"
  rm -rf "$tmp"
  mkdir "$seeds/done"
fi
export LSAN_OPTIONS=suppressions=$PWD/fuzz/lsan.supp
export GESTURECL_FUZZ_TAKE=$PWD/$build/take/synth_001.safetensors

# One target per core at a time; each runs single-process (its executions are its own).
run_one() {
  local t=$1 corpus=$build/corpus/$1 findings=$build/findings/$1 log=$build/fuzz_$1.log
  mkdir -p "$corpus" "$findings"
  local committed=()
  [ -d fuzz/corpus/"$t" ] && committed=(fuzz/corpus/"$t")
  local limit=(-runs="$runs")
  [ -n "$seconds" ] && limit=(-max_total_time="$seconds")
  local start result
  start=$(date +%s)
  if "$build/fuzz/fuzz_$t" "${limit[@]}" -timeout=20 -rss_limit_mb=4096 -malloc_limit_mb=2048 -max_len=65536 \
       -artifact_prefix="$findings/" "$corpus" "$seeds/$t" "${committed[@]}" >"$log" 2>&1; then
    result="no finding"
  else
    result="FINDING (see $log and $findings/)"
  fi
  local execs
  execs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#' || true)
  printf '%-12s %12s %8s  %s\n' "$t" "${execs:-0}" "$(($(date +%s) - start))" "$result" > "$build/fuzz_$t.result"
}
printf '%-12s %12s %8s  %s\n' target executions seconds result
running=0
for t in $targets; do
  run_one "$t" &
  running=$((running + 1))
  if ((running >= jobs)); then wait -n || true; running=$((running - 1)); fi
done
wait || true
status=0
for t in $targets; do
  cat "$build/fuzz_$t.result"
  if grep -q FINDING "$build/fuzz_$t.result"; then status=1; fi
done
if [ -n "$save" ]; then  # the committed corpus: the inputs of this run that add coverage, merged
  for t in $targets; do
    mkdir -p fuzz/corpus/"$t"
    "$build/fuzz/fuzz_$t" -merge=1 -max_len=65536 -timeout=20 fuzz/corpus/"$t" "$build/corpus/$t" "$seeds/$t" \
      >"$build/merge_$t.log" 2>&1 || echo "fuzz.sh: merging $t failed (see $build/merge_$t.log)"
    # Kept small for the repository: inputs up to 16 kB (the generated seeds bring the large ones).
    find fuzz/corpus/"$t" -type f -size +16k -delete
    echo "fuzz/corpus/$t: $(find fuzz/corpus/"$t" -type f | wc -l) inputs, $(du -sh fuzz/corpus/"$t" | cut -f1)"
  done
fi
exit $status
