// Shared pieces of the benchmark binary (bench/*.cpp, one file per operation family):
// the device, the short/full mode, timing of device work with OpenCL profiling events, and
// wall-clock timing of peers.
//
// Every case reports its throughput as a counter (GFLOP/s, or GB/s for memory-bound cases),
// and, where a peer exists, the peer's figure measured in the same run on the same shape and
// the ratio ours / peer beside it. FLOP models are in bench/flops.hpp, written once.
#pragma once

#include <benchmark/benchmark.h>

#include <chrono>
#include <functional>
#include <string>

#include "backend/context.hpp"
#include "backend/profiling.hpp"

namespace gesturecl::bench {

Context& bench_context();

// --short: fewer shapes and iterations (CI, under 3 minutes on 2 cores); full mode otherwise.
bool short_mode();
void set_short_mode(bool on);

// --kernel-profile: after each device case, one more call of its work is recorded by a
// LaunchProfile (backend/profiling.hpp) and its per-kernel breakdown printed to stderr;
// --kernel-profile=range tells the launches of one kernel apart by their global range.
bool kernel_profile_mode();
bool kernel_profile_by_range();
void set_kernel_profile_mode(bool on, bool by_range);

// Device seconds of the commands `work` enqueues: from a marker before to a marker after
// (OpenCL profiling), waiting for the second; wall seconds of the work and a clFinish where the
// driver's timestamps are unusable (measure_seconds in backend/profiling.hpp; the bench says so
// when it starts, and in its JSON context as timing=wall).
double device_seconds(const std::function<void()>& work);

// Wall seconds of one call of `work` (which must wait for its own completion).
inline double wall_seconds(const std::function<void()>& work) {
  const auto start = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// One timed call of a peer: its wall seconds (the peer waits for its own completion). Peers
// are made outside the timing (primitives, layouts, a warm-up call); an empty PeerCall is no
// peer (oneDNN not built in).
using PeerCall = std::function<double()>;

// The PeerCall of `work` (a warm-up call runs first, when the timer is made).
PeerCall wall_timer(std::function<void()> work);

// Runs the benchmark loop: each iteration's manual time is the device time of `work`. Sets
// the counters <unit> (amount per iteration, in units of 1e9 per second of device time:
// FLOPs for GFLOP/s, bytes for GB/s), wall_ms (host time per iteration, enqueue included),
// launches (kernel launches per iteration), best_ms (the fastest iteration's device time), and,
// with a peer, peer_<unit>, peer_ms, peer_calls (as many as our iterations) and
// ratio = peer_ms / best_ms.
//
// The peer is timed side by side with us: one call of it after each of our iterations (outside
// the benchmark's timing), so both sides run as many times, interleaved, and both are judged
// by their best. A shared 2-core machine has slow phases of seconds (the other vCPU taken
// from us); interleaving spreads them over both sides. In the first training-step rounds
// (docs/performance-log.md) the peer ran its calls before ours and the ratio put our mean
// against the peer's best.
void run_device_case(benchmark::State& state, double amount, const std::function<void()>& work,
                     const PeerCall& peer = nullptr, const std::string& unit = "GFLOP/s");

// Registration functions of the bench/*.cpp files (called by bench_main.cpp).
void register_backend_benchmarks();
void register_gemm_benchmarks();
void register_dropout_benchmarks();
void register_tensor_ops_benchmarks();
void register_recurrent_benchmarks();
void register_minibatch_benchmarks();
void register_training_step_benchmarks();
void register_generator_benchmarks();
void register_stream_benchmarks();

}  // namespace gesturecl::bench
