#include "bench/bench_util.hpp"

#include <algorithm>
#include <iostream>

#include "tune/tuning_file.hpp"

namespace gesturecl::bench {

namespace {
bool g_short = false;
bool g_profile = false, g_profile_by_range = false;
}

void set_short_mode(bool on) { g_short = on; }
bool short_mode() { return g_short; }
void set_kernel_profile_mode(bool on, bool by_range) {
  g_profile = on;
  g_profile_by_range = by_range;
}
bool kernel_profile_by_range() { return g_profile_by_range; }
bool kernel_profile_mode() { return g_profile; }

Context& bench_context() {
  // The device's tuning file as every command uses it (tune/tuning_file.hpp; GESTURECL_TUNING=off
  // for the defaults); bench_main records which in the JSON's context.
  static Context* ctx = [] {
    const DeviceInfo device = select_device_from_env();
    return new Context(device, tune::find_tuning(device).tuning);  // never destroyed: see tests
  }();
  return *ctx;
}

double device_seconds(const std::function<void()>& work) {
  return measure_seconds(bench_context(), work);
}

PeerCall wall_timer(std::function<void()> work) {
  work();
  return [work = std::move(work)] { return wall_seconds(work); };
}

void run_device_case(benchmark::State& state, double amount, const std::function<void()>& work,
                     const PeerCall& peer, const std::string& unit) {
  Context& ctx = bench_context();
  device_seconds(work);  // warm-up: program builds, workspace allocation
  double device_total = 0.0, wall_total = 0.0, best = 1e30, peer_best = 1e30, peer_calls = 0.0;
  const std::uint64_t launches_before = ctx.launch_count(), waits_before = ctx.host_wait_count();
  for (auto _ : state) {
    double s = 0.0;
    wall_total += wall_seconds([&] { s = device_seconds(work); });
    device_total += s;
    best = std::min(best, s);
    if (peer) {
      state.PauseTiming();
      peer_best = std::min(peer_best, peer());
      peer_calls += 1.0;
      state.ResumeTiming();
    }
    state.SetIterationTime(s);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters[unit] = amount * n / device_total / 1e9;
  state.counters["wall_ms"] = wall_total / n * 1e3;
  state.counters["launches"] = static_cast<double>(ctx.launch_count() - launches_before) / n;
  state.counters["host_waits"] = static_cast<double>(ctx.host_wait_count() - waits_before) / n;
  state.counters["best_ms"] = best * 1e3;
  if (peer) {
    state.counters["peer_" + unit] = amount / peer_best / 1e9;
    state.counters["peer_ms"] = peer_best * 1e3;
    state.counters["peer_calls"] = peer_calls;
    state.counters["ratio"] = peer_best / best;  // best against best, interleaved: bench_util.hpp
  }
  if (kernel_profile_mode()) {
    LaunchProfile profile(ctx, kernel_profile_by_range());
    work();
    std::cerr << "kernel profile of one call of the case above:\n"
              << format_launch_profile(profile.summary(), kernel_profile_by_range() ? 40 : 25);
  }
}

}  // namespace gesturecl::bench
