// The cost floor every kernel pays on the selected device: the device time of a near-empty
// launch (what a time loop of T steps pays per step; wall_ms adds the host's enqueue and wait)
// and the bandwidth of a streaming kernel (y = a x + y, 12 bytes per element).
#include <vector>

#include "backend/buffer.hpp"
#include "backend/kernel.hpp"
#include "bench/bench_util.hpp"

namespace gesturecl::bench {

namespace {
void smoke_axpy(benchmark::State& state, int n) {
  Context& ctx = bench_context();
  Buffer<float> x(ctx, std::vector<float>(n, 1.0f)), y(ctx, std::vector<float>(n, 0.0f));
  Kernel axpy(ctx, {"smoke.cl"}, "smoke_axpy");
  axpy.args(n, 1e-3f, x, y);
  run_device_case(state, 12.0 * n, [&] { axpy.launch(n, 64); }, nullptr, "GB/s");
}
}  // namespace

void register_backend_benchmarks() {
  for (const int n : {1, 1 << 20}) {
    benchmark::RegisterBenchmark(("smoke_axpy/n:" + std::to_string(n)).c_str(),
                                 [n](benchmark::State& s) { smoke_axpy(s, n); })
        ->UseManualTime()
        ->Unit(benchmark::kMicrosecond)
        ->Iterations(short_mode() ? 50 : 1000);
  }
}

}  // namespace gesturecl::bench
