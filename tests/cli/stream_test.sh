#!/usr/bin/env bash
# `gesturecl generate MODEL - --stream` end to end: speech on standard input (a WAV stream, raw
# PCM, a FIFO fed slowly) gives on standard output the bytes `generate -o FILE` writes for the
# same speech (csv, jsonl, 100 and 20 fps, any --chunk-ms); frames leave before the input has
# ended; --quiet keeps the motion and drops the report; misuse and bad streams are refused with
# one line.
#   tests/cli/stream_test.sh path/to/gesturecl
set -uo pipefail
exe=$1
dir=$(mktemp -d)
trap 'kill -9 $(jobs -p) 2>/dev/null; rm -rf "$dir"' EXIT
cd "$dir"
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
command -v espeak-ng >/dev/null || { echo "SKIP: espeak-ng is not installed"; exit 0; }

# A model with paper sizes (untrained: init) and the normalisation of a prepared corpus, and
# 12 s of its speech at 22.05 kHz (resampled on the way in).
"$exe" synth -o corpus --minutes 0.2 --seed 4 --take-seconds 12 >/dev/null || { echo "FAIL: synth fixture"; exit 1; }
"$exe" prepare corpus -o cache >/dev/null || { echo "FAIL: prepare fixture"; exit 1; }
"$exe" init -o model.safetensors --dataset cache >/dev/null || { echo "FAIL: init fixture"; exit 1; }
speech=corpus/synth_001.wav

same() {  # same WHAT OFFLINE_ARGS -- STREAM_ARGS (stdin from $speech unless STDIN is set)
  local what=$1; shift
  local off=() str=()
  while [ "$1" != "--" ]; do off+=("$1"); shift; done
  shift
  str=("$@")
  "$exe" --quiet generate model.safetensors "$speech" "${off[@]}" || { fail "$what: offline generate"; return; }
  "$exe" generate model.safetensors - --stream "${str[@]}" < "${STDIN:-$speech}" > stream.out 2> stream.err ||
    { fail "$what: generate --stream exited $? ($(cat stream.err))"; return; }
  local file
  file=${off[1]}
  cmp -s "$file" stream.out || fail "$what: the streamed motion differs from $file ($(cmp "$file" stream.out 2>&1 | head -1))"
  grep -q '^generate --stream: .* s of speech at .* Hz -> .* frames at .* compute .* x real time' stream.err ||
    fail "$what: no report on standard error: $(cat stream.err)"
  [ "$(wc -l < stream.out)" -gt 100 ] || fail "$what: only $(wc -l < stream.out) lines"
}
same "csv, 100 fps" -o off.csv -- --format csv
same "jsonl, 100 fps" -o off.jsonl -- --format jsonl
same "csv, 20 fps, 250 ms pieces" -o off20.csv --fps 20 -- --fps 20 --chunk-ms 250
same "jsonl, 1 ms pieces" -o off1.jsonl -- --format jsonl --chunk-ms 1
# Raw PCM: the WAV's samples without its header (libsndfile writes 44 bytes for 16-bit PCM).
/usr/bin/python3 - "$speech" <<'PY' || fail "raw PCM fixture"
import sys, wave
with wave.open(sys.argv[1]) as w:
    assert w.getsampwidth() == 2 and w.getnchannels() == 1, (w.getsampwidth(), w.getnchannels())
    open("speech.raw", "wb").write(w.readframes(w.getnframes()))
    open("rate", "w").write(str(w.getframerate()))
PY
STDIN=speech.raw same "raw s16le" -o offraw.csv -- --raw s16le --rate "$(cat rate)" --channels 1

# Frames leave before the input ends: a FIFO gets the first 6 s, and the motion must show
# frames of them while the writer still holds the FIFO open.
mkfifo fifo
"$exe" generate model.safetensors fifo --stream > live.csv 2> live.err &
gen=$!
exec 3> fifo
rate=$(cat rate)
head -c $((44 + 2 * rate * 6)) "$speech" >&3
early=0
for _ in $(seq 1 300); do
  early=$(grep -c '^[0-9]' live.csv || true)
  [ "$early" -ge 400 ] && break
  sleep 0.1
done
[ "$early" -ge 400 ] || fail "the first 6 s gave $early frames before the stream ended (want >= 400 of 600)"
tail -c +$((44 + 2 * rate * 6 + 1)) "$speech" >&3
exec 3>&-
wait $gen || fail "generate on a FIFO exited $? ($(cat live.err))"
cmp -s off.csv live.csv || fail "the FIFO's motion differs from the offline file"

# --quiet: the motion stays on standard output, the report goes.
"$exe" --quiet generate model.safetensors - --stream < "$speech" > quiet.out 2> quiet.err || fail "--quiet --stream"
cmp -s off.csv quiet.out || fail "--quiet changed the motion"
[ ! -s quiet.err ] || fail "--quiet still reports: $(cat quiet.err)"

# Misuse (usage status 2) and bad streams (status 1), each one line naming the problem.
refuse() {  # refuse STATUS TEXT ARGS... (standard input from $input)
  local want=$1 text=$2; shift 2
  "$exe" "$@" < "${input:-/dev/null}" > out.txt 2> err.txt
  local got=$?
  [ "$got" = "$want" ] || fail "$*: exit $got, want $want ($(cat err.txt))"
  grep -qF -- "$text" err.txt || fail "$*: the message lacks '$text': $(cat err.txt)"
  [ "$(grep -c 'gesturecl: error:' err.txt)" = 1 ] || fail "$*: not one error line: $(cat err.txt)"
}
refuse 2 "needs --stream" generate model.safetensors - -o x.csv
refuse 2 "--raw requires --stream" generate model.safetensors "$speech" -o x.csv --raw s16le
refuse 2 "redirect it" generate model.safetensors - --stream -o x.csv
refuse 2 "--output (or --stream)" generate model.safetensors "$speech"
refuse 1 "--stream writes csv or jsonl, not bvh" generate model.safetensors - --stream --format bvh
refuse 1 "standard input: cannot read as an audio stream" generate model.safetensors - --stream
echo "this is not a WAV stream, only words" > words.txt
input=words.txt refuse 1 "standard input: cannot read as an audio stream" generate model.safetensors - --stream
input=/dev/null refuse 1 "no audio" generate model.safetensors - --stream --raw s16le
refuse 2 "--rate" generate model.safetensors - --stream --raw s16le --rate 10

if ((failures)); then
  echo "$failures failure(s)"
  exit 1
fi
echo "generate --stream: the streamed bytes equal the files (csv, jsonl, 20 and 100 fps, 1 to 250 ms pieces, raw PCM, a FIFO with frames out before its end), --quiet, 9 refusals"
