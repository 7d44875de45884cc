#!/usr/bin/env bash
# `gesturecl bench --json OUT`: the file is Google Benchmark's JSON with our counters per case
# and the context block (device, driver, platform, CPU, build, compiler, version, commit,
# timing); it appears only when the run completes; a bad --json is refused; the ratio is the
# peer's best over our best iteration, the peer called once after each of ours. The LSTM forward
# case runs oneDNN's forward_inference peer, which fails the run if it computed nothing.
#   tests/bench/bench_json_test.sh path/to/gesturecl
set -euo pipefail
exe=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$exe" bench --short --json "$dir/bench.json" --benchmark_filter='smoke_axpy|gemm_nn/recurrent|^lstm_forward/T100_I256_H256/B:64' >"$dir/out" 2>&1 ||
  { cat "$dir/out"; fail "bench --json exited $?"; }
[ -s "$dir/bench.json" ] || fail "no $dir/bench.json"
[ ! -e "$dir/bench.json.tmp" ] || fail "the temporary file was left behind"
grep -q '"name"' "$dir/out" && fail "JSON went to stdout as well"
/usr/bin/python3 - "$dir/bench.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
ctx = d["context"]
for key in ["gesturecl_device", "gesturecl_device_type", "gesturecl_driver_version", "gesturecl_platform",
            "gesturecl_platform_version", "cpu_model", "num_cpus", "build_type", "compiler",
            "gesturecl_version", "gesturecl_commit", "timing", "mode"]:
    assert key in ctx and str(ctx[key]) != "", f"context lacks {key}"
assert ctx["timing"] in ("device", "wall"), ctx["timing"]
assert ctx["mode"] == "short", ctx["mode"]
cases = d["benchmarks"]
assert len(cases) >= 2, f"{len(cases)} cases"
for c in cases:
    for key in ["name", "real_time", "time_unit", "wall_ms", "launches", "host_waits", "best_ms"]:
        assert key in c, f"{c['name']} lacks {key}"
    # best_ms is the fastest iteration: never above the mean Google Benchmark reports.
    if c.get("run_type", "iteration") != "iteration":
        continue
    mean_ms = c["real_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[c["time_unit"]]
    assert 0 < c["best_ms"] <= mean_ms * (1 + 1e-6), f"{c['name']}: best_ms {c['best_ms']}, mean {mean_ms}"
gemm = [c for c in cases if c["name"].startswith("gemm_nn/recurrent")]
assert gemm, "no gemm case"
for key in ["GFLOP/s", "peer_GFLOP/s", "peer_ms", "ratio"]:
    assert key in gemm[0], f"gemm lacks {key}"
assert gemm[0]["ratio"] > 0 and gemm[0]["peer_ms"] > 0
# The ratio is best against best (bench/bench_util.hpp): the peer's best over our best iteration.
for c in cases:
    if "ratio" in c and c.get("run_type", "iteration") == "iteration":
        # ... and the peer ran side by side with us, one call after each of our iterations.
        assert c["peer_calls"] == c["iterations"], f"{c['name']}: {c['peer_calls']} peer calls, {c['iterations']} iterations"
        want = c["peer_ms"] / c["best_ms"]
        assert abs(c["ratio"] / want - 1) < 1e-3, f"{c['name']}: ratio {c['ratio']}, peer_ms/best_ms {want}"
# oneDNN's LSTM forward_inference (packed iteration weights): the peer refuses to report a time
# when its output was not computed (bench/onednn_peer.cpp), so the run above would have failed.
lstm = [c for c in cases if c["name"].startswith("lstm_forward/")]
assert lstm, "no lstm_forward case"
if "peer_ms" in lstm[0]:
    assert lstm[0]["peer_ms"] > 0 and lstm[0]["ratio"] > 0
print(f"bench_json_test: {len(cases)} cases, context of {ctx['gesturecl_device']}")
PY

set +e
"$exe" bench --short --json >"$dir/out2" 2>&1
status=$?
set -e
[[ $status != 0 ]] || fail "--json without a file name was accepted"
grep -q -- "gesturecl: error: bench: --json needs a value" "$dir/out2" || { cat "$dir/out2"; fail "the --json message"; }
echo "bench_json_test: all checks passed"
