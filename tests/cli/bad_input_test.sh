#!/usr/bin/env bash
# Every command with a table of bad inputs: each must exit with status 1 (or CLI11's
# usage status for a bad flag) and a one-line message that names the file or the flag and the
# problem, never a crash (status >= 128), never a C++ library's words (std::, basic_filebuf,
# _M_, type_error). Then interruptions: synth, prepare and init are killed (SIGKILL and
# SIGTERM) at random points, and what is on disk must be the previous good state (or the new
# complete one), never a mix; after SIGTERM no PATH.tmp may be left.
#   tests/cli/bad_input_test.sh path/to/gesturecl [kill rounds per command, default 3]
set -uo pipefail
exe=$1
rounds=${2:-3}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }

# --- fixtures: a corpus of one take, its cache, a checkpoint with its normalisation ---
"$exe" synth -o corpus --minutes 0.1 --seed 2 >/dev/null || { echo "FAIL: synth fixture"; exit 1; }
"$exe" prepare corpus -o cache >/dev/null || { echo "FAIL: prepare fixture"; exit 1; }
printf '[generator]\ndense = 16\ngru = 16\n[minibatch_discriminator]\nkernels = 4\n[model]\nframes = 20\n' > small.toml
"$exe" init -o model.safetensors -c small.toml --dataset cache >/dev/null || { echo "FAIL: init fixture"; exit 1; }
echo hello > text.txt
printf 'frame,time,a_x\n' > bad.csv
echo '[1, 2]' > bad.json
printf 'frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,0.01,1,2\n' > short.csv
mkdir empty mine dir_map.toml dir_cache dir_cache/dataset.json
echo "keep me" > mine/notes.txt
head -c 1000 model.safetensors > cut.safetensors
# A checkpoint whose generator GRU weight has a zero dimension, and one whose is 0-D.
/usr/bin/python3 - model.safetensors <<'PY'
import json, struct, sys
src = sys.argv[1]
b = open(src, 'rb').read()
n = struct.unpack('<Q', b[:8])[0]
h = json.loads(b[8:8 + n]); data = b[8 + n:]
for name, shape in (('zero_dim', [0, 16]), ('zero_d', [])):
    out, blobs, off = {}, [], 0
    for k, v in h.items():
        if k == '__metadata__':
            continue
        s, e = v['data_offsets']; blob = data[s:e]; sh = v['shape']
        if k == 'generator.gru.weight_hh_l0':
            sh = shape; count = 1
            for d in shape: count *= d
            blob = b'\0' * (4 * count)
        out[k] = {'dtype': 'F32', 'shape': sh, 'data_offsets': [off, off + len(blob)]}
        off += len(blob); blobs.append(blob)
    out['__metadata__'] = h['__metadata__']
    t = json.dumps(out).encode(); t += b' ' * ((8 - len(t) % 8) % 8)
    open(name + '.safetensors', 'wb').write(struct.pack('<Q', len(t)) + t + b''.join(blobs))
PY
# The same checkpoint with a 2-D weight stored 1-D (its values and count unchanged).
/usr/bin/python3 - model.safetensors <<'PY'
import json, struct, sys
b = open(sys.argv[1], 'rb').read()
n = struct.unpack('<Q', b[:8])[0]
h = json.loads(b[8:8 + n])
w = h['generator.fc_in.weight']; w['shape'] = [w['shape'][0] * w['shape'][1]]
t = json.dumps(h).encode(); t += b' ' * ((8 - len(t) % 8) % 8)
open('flat.safetensors', 'wb').write(struct.pack('<Q', len(t)) + t + b[8 + n:])
PY
cp -r cache badcache
mkdir arraycache && echo '[1, 2]' > arraycache/dataset.json
# dataset.json fields of the wrong JSON kind, each named in words.
for k in takes_item joint_map validation_take; do
  cp -r cache "shape_$k"
  /usr/bin/python3 -c "
import json, sys; k = sys.argv[1]; p = 'shape_' + k + '/dataset.json'; j = json.load(open(p))
if k == 'takes_item': j['takes'] = [5]
if k == 'joint_map': j['joint_map'] = []
if k == 'validation_take': j['validation'] = [{'take': 'nosuch', 'start': 0, 'end': 10}]
json.dump(j, open(p, 'w'))" "$k"
done
# A config key of 100 kB: named, not echoed whole.
/usr/bin/python3 -c "print('[train]'); print('k' * 100000 + ' = 1')" > longkey.toml
cp -r cache typecache
/usr/bin/python3 -c "
import json; p='typecache/dataset.json'; j=json.load(open(p)); j['takes']='all'; json.dump(j,open(p,'w'))"
/usr/bin/python3 -c "
import json; p='badcache/dataset.json'; j=json.load(open(p)); j['normalisation']['speech_std'][0]=0; json.dump(j,open(p,'w'))"

# --- the table: expected status, a part of the message, then the command's arguments ---
# (status 2 is a usage error: one line "gesturecl: error: ..." naming the bad word; 1 is a
# failure of the work on bad input)
cases=(
  "2|--seed|init -o x.safetensors --seed -1"
  "2|--seed|init -o x.safetensors --seed 99999999999999999999"
  "2|--seed|synth -o s --seed="
  "2|unknown command 'fly'|fly"
  "2|unknown command 'trian'; did you mean 'train'?|trian"
  "2|generate: unknown option '--bogus'|generate --bogus"
  "2|init: unknown option '--seeed'; did you mean '--seed'?|init --seeed 3"
  "2|generate: --fps: 30 not in {100,20}|generate model.safetensors corpus/synth_001.wav --fps 30 -o g.bvh"
  "2|--quiet and --verbose together|devices --quiet --verbose"
  "1|text.txt:1:|init -o x.safetensors -c text.txt"
  "1|speech deviation 0 is 0|init -o x.safetensors -c small.toml --dataset badcache"
  "1|empty/dataset.json|init -o x.safetensors --dataset empty"
  "1|nodir/x.safetensors: cannot write|init -o nodir/x.safetensors -c small.toml"
  "1|text.txt: not a valid safetensors file|inspect text.txt"
  "1|cut.safetensors: not a valid safetensors file|inspect cut.safetensors"
  "1|/dev/zero: not a valid safetensors file: not a regular file|inspect /dev/zero"
  "1|empty: no take could be prepared|prepare empty -o c2"
  "1|text.txt: exists and is not a folder|prepare corpus -o text.txt"
  "1|mine: exists and is not a prepared dataset|prepare corpus -o mine"
  "1|mine: exists and is not a synthetic corpus|synth -o mine --minutes 0.1"
  "1|no joint map 'nosuchmap'|prepare corpus -o c3 --joint-map nosuchmap"
  "1|empty/dataset.json: no prepared dataset|train empty -o run1"
  "1|arraycache/dataset.json: not a gesturecl dataset index (a JSON array|train arraycache -o run4"
  "1|typecache/dataset.json: 'takes' is a JSON string, where an array belongs|train typecache -o run5"
  "1|shape_takes_item/dataset.json: takes[0]: a JSON number, where an object with 'name' belongs|train shape_takes_item -o run6"
  "1|shape_joint_map/dataset.json: 'joint_map' is a JSON array, where an object belongs|train shape_joint_map -o run7"
  "1|shape_validation_take/dataset.json: validation[0]: take 'nosuch' is not listed in 'takes'|train shape_validation_take -o run8"
  "1|longkey.toml:2:1: unknown key 'kkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkkk... (100000 characters)' in [train]|init -o x.safetensors -c longkey.toml"
  "1|flat.safetensors: 1 tensor stored with a shape other than its layer's|inspect flat.safetensors"
  "1|dir_cache/dataset.json: not a regular file|train dir_cache -o run3"
  "1|dir_map.toml: not a regular file|prepare corpus -o c4 --joint-map dir_map.toml"
  "1|speech deviation 0 is 0|train badcache -o run2 -c small.toml"
  "1|synth_001.bvh: cannot read as audio|generate model.safetensors corpus/synth_001.bvh -o g.bvh"
  "1|unknown motion format 'fbx'|generate model.safetensors corpus/synth_001.wav -o g.fbx"
  "1|text.txt: not a valid safetensors file|generate text.txt corpus/synth_001.wav -o g.bvh"
  "1|/dev/zero: not a regular file|generate model.safetensors /dev/zero -o g.bvh"
  "1|empty/model.safetensors|eval empty"
  "1|text.txt: cannot import|view text.txt -o v.html"
  "1|text.txt: cannot read as audio|view corpus/synth_001.bvh --audio text.txt -o v.html"
  "1|bad.csv:1: the header is not frame,time|view bad.csv -o v.html"
  "1|bad.json: not a JSON object|view bad.json -o v.html"
  "1|short.csv:3: 4 values, the header has 5|render short.csv -o v.mp4"
  "1|above the motions' lowest rate (120|render corpus/synth_001.bvh --fps 200 -o v.mp4"
)
for c in "${cases[@]}"; do
  IFS='|' read -r want part args <<<"$c"
  # shellcheck disable=SC2086
  "$exe" $args >out.txt 2>err.txt
  rc=$?
  msg=$(cat err.txt out.txt)
  if [[ $rc != "$want" ]]; then fail "'$args': exit status $rc, expected $want: $msg"; continue; fi
  [[ $msg == *"$part"* ]] || fail "'$args': the message lacks '$part': $msg"
  if grep -qE 'std::|basic_filebuf|_M_|type_error|what\(\)' <<<"$msg"; then fail "'$args': a library's words reach the user: $msg"; fi
  if [[ $want == 2 ]] && { [[ $(wc -l <err.txt) != 1 ]] || ! grep -q '^gesturecl: error: ' err.txt; }; then
    fail "'$args': a usage error is not one line 'gesturecl: error: ...': $(cat err.txt)"
  fi
  echo "ok   $args -> $(head -1 err.txt)"
done
# Empty strings, which the table cannot hold.
for args in "synth -o" "init -o" "generate model.safetensors corpus/synth_001.wav -o" "view corpus/synth_001.bvh -o"; do
  # shellcheck disable=SC2086
  "$exe" $args '' >out.txt 2>err.txt
  rc=$?
  [[ $rc == 2 ]] && grep -q -- "--output: is empty" err.txt || fail "'$args \'\'': exit status $rc: $(cat err.txt)"
done
"$exe" synth -o s --seed '' >out.txt 2>err.txt
[[ $? == 2 ]] && grep -q -- "--seed: is empty" err.txt || fail "'synth --seed \'\'': $(cat err.txt)"
echo "ok   -o '' and --seed '' refused"
[[ -f mine/notes.txt ]] || fail "a refused prepare or synth touched the user's folder"
# A long input is quoted shortened: no message of the table is longer than a screen's lines.
"$exe" init -o x.safetensors -c longkey.toml 2>err.txt && fail "the 100 kB key was accepted"
(($(wc -c <err.txt) < 400)) || fail "the 100 kB key is echoed: $(wc -c <err.txt) bytes of message"
"$exe" inspect flat.safetensors >out.txt 2>&1
grep -q "! weight is stored as \[" out.txt && grep -q "the Dense layer's is \[" out.txt ||
  fail "inspect does not mark the 1-D weight: $(cat out.txt)"
echo "ok   inspect flat.safetensors -> $(grep '!' out.txt | sed 's/^ *//')"
# inspect on malformed tensors: described, never a crash.
for f in zero_dim zero_d; do
  "$exe" inspect "$f.safetensors" >out.txt 2>&1
  rc=$?
  if ((rc >= 2)); then fail "inspect $f.safetensors: exit status $rc: $(cat out.txt)"; fi
  grep -q "weight_hh_l0 has shape" out.txt || fail "inspect $f.safetensors does not name the odd shape: $(cat out.txt)"
  echo "ok   inspect $f.safetensors -> $(grep 'weight_hh_l0 has shape' out.txt | sed 's/^ *//')"
done

# --- interruptions ---
# A run is killed at a random instant in its first ~2.5 s (most runs take longer).
kill_at_random() {  # signal, then the command
  local sig=$1; shift
  "$@" >/dev/null 2>&1 &
  local pid=$!
  sleep "0.$((RANDOM % 10))$((RANDOM % 10))"
  sleep "$((RANDOM % 3)).$((RANDOM % 10))"
  kill "-$sig" "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  return 0
}
listing() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 sha1sum) 2>/dev/null; }
# A .tmp that was not there before ($2: the list then): a SIGTERM must not leave its own. One
# that a SIGKILL left before may still be there when the SIGTERM came before the command reached
# its write (a slow start: the sanitizer build); the next run for the same output removes it.
no_new_tmp() {
  local new
  new=$(comm -13 <(echo "$2") <(find . -name '*.tmp' | sort) | grep . | head -3 | tr '\n' ' ')
  if [[ -n $new ]]; then fail "$1: left $new"; fi
}

"$exe" synth -o k_corpus --minutes 0.1 --seed 5 >/dev/null
good_corpus=$(listing k_corpus)
"$exe" prepare corpus -o k_cache >/dev/null
good_cache=$(listing k_cache)
cp model.safetensors k_model.safetensors
good_model=$(sha1sum < k_model.safetensors)
for ((r = 0; r < rounds; ++r)); do
  for sig in KILL TERM; do
    before=$(find . -name '*.tmp' | sort)
    kill_at_random $sig "$exe" synth -o k_corpus --minutes 0.5 --seed 6
    now=$(listing k_corpus)
    if [[ $now != "$good_corpus" ]]; then
      # Only the complete new corpus may replace the previous one: 3 takes of 10 s... it must prepare.
      "$exe" prepare k_corpus -o k_check >/dev/null 2>&1 || fail "synth killed ($sig): k_corpus is neither the previous corpus nor a complete one"
      rm -rf k_check
      good_corpus=$now
    fi
    kill_at_random $sig "$exe" prepare corpus -o k_cache
    now=$(listing k_cache)
    [[ $now == "$good_cache" ]] || "$exe" init -o k_check.safetensors -c small.toml --dataset k_cache >/dev/null 2>&1 ||
      fail "prepare killed ($sig): k_cache is neither the previous cache nor a readable one"
    good_cache=$(listing k_cache)
    kill_at_random $sig "$exe" init -o k_model.safetensors -c small.toml --seed "$r"
    now=$(sha1sum < k_model.safetensors)
    [[ $now == "$good_model" ]] || "$exe" inspect k_model.safetensors >/dev/null 2>&1 ||
      fail "init killed ($sig): k_model.safetensors is neither the previous checkpoint nor a readable one"
    good_model=$now
    if [[ $sig == TERM ]]; then no_new_tmp "a SIGTERM" "$before"; fi
    echo "ok   round $r, SIG$sig: synth, prepare and init left a good state"
  done
done
# What SIGKILL left (staging folders, a .tmp) is cleaned by the next run for the same output.
"$exe" synth -o k_corpus --minutes 0.1 --seed 5 >/dev/null || fail "synth after the kills"
"$exe" prepare corpus -o k_cache >/dev/null || fail "prepare after the kills"
"$exe" init -o k_model.safetensors -c small.toml --seed 9 >/dev/null || fail "init after the kills"
if find . -name '*.tmp' | grep -q .; then fail "a .tmp of a killed run remains after the next run: $(find . -name '*.tmp' | tr '\n' ' ')"; fi
if ls -d k_corpus.partial-* k_cache.partial-* k_corpus.old-* k_cache.old-* 2>/dev/null | grep -q .; then
  fail "leftovers of killed runs remain after the next run: $(ls -d ./*.partial-* ./*.old-* 2>/dev/null | tr '\n' ' ')"
fi
if ((failures)); then echo "$failures failures"; exit 1; fi
echo "bad input: ${#cases[@]} cases and $((rounds * 2 * 3)) interruptions passed"
