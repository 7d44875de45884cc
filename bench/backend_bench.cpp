// backend_bench: the cost floor every kernel pays on the selected device — the device time of
// a near-empty launch (what a time loop of T steps pays per step) and the bandwidth of a
// streaming kernel — timed with OpenCL profiling events.
#include <benchmark/benchmark.h>

#include <vector>

#include "backend/buffer.hpp"
#include "backend/kernel.hpp"
#include "backend/profiling.hpp"

namespace {

using namespace gesturecl;

Context& bench_context() {
  static Context ctx(select_device_from_env());
  return ctx;
}

// y = a x + y over n floats: 12 bytes of traffic per element.
void BM_smoke_axpy(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Context& ctx = bench_context();
  Buffer<float> x(ctx, std::vector<float>(n, 1.0f)), y(ctx, std::vector<float>(n, 0.0f));
  Kernel axpy(ctx, {"smoke.cl"}, "smoke_axpy");
  axpy.args(n, 1e-3f, x, y);
  axpy.launch(n, 64).wait();  // warm-up
  double device_seconds = 0.0;
  for (auto _ : state) {
    const cl::Event e = axpy.launch(n, 64);
    const double s = event_seconds(e, e);
    device_seconds += s;
    state.SetIterationTime(s);
  }
  // Bytes moved over device time (not the host time, which includes enqueue and wait).
  state.counters["GB/s"] = 12.0 * n * static_cast<double>(state.iterations()) / device_seconds / 1e9;
  state.SetLabel(ctx.device().device_name);
}
BENCHMARK(BM_smoke_axpy)->Arg(1)->Arg(1 << 20)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
