// Dropout masks (kernels/dropout.cl, Philox-4x32-10 from kernels/philox.cl) and their
// application, at the size of the generator's dropout (T = 100, B = 32, 256 units: 819,200
// values) and 2^20. A mask is write-only memory traffic plus the RNG: GB/s counts the 4 bytes
// written per value, so the gap to smoke_axpy's bandwidth is the cost of the RNG.
#include <vector>

#include "bench/bench_util.hpp"
#include "nn/layers/dropout.hpp"

namespace gesturecl::bench {

namespace {
void dropout_mask_case(benchmark::State& state, int n) {
  Context& ctx = bench_context();
  Buffer<float> mask(ctx, size_t(n));
  nn::Dropout drop(ctx);
  std::uint32_t step = 0;
  run_device_case(state, 4.0 * n, [&] { drop.mask(mask, n, 0.2f, {1, step++, 3}); }, nullptr, "GB/s");
}

void dropout_apply_case(benchmark::State& state, int n) {
  Context& ctx = bench_context();
  Buffer<float> x(ctx, std::vector<float>(size_t(n), 1.0f)), y(ctx, size_t(n)), mask(ctx, std::vector<float>(size_t(n), 1.25f));
  nn::Dropout drop(ctx);
  run_device_case(state, 12.0 * n, [&] { drop.apply_seq(y, x, mask, 1, n); }, nullptr, "GB/s");
}
}  // namespace

void register_dropout_benchmarks() {
  for (const int n : {100 * 32 * 256, 1 << 20}) {
    if (short_mode() && n != 100 * 32 * 256) continue;
    benchmark::RegisterBenchmark(("dropout_mask/n:" + std::to_string(n)).c_str(),
                                 [n](benchmark::State& s) { dropout_mask_case(s, n); })
        ->UseManualTime()->Unit(benchmark::kMicrosecond)->Iterations(short_mode() ? 10 : 100);
    benchmark::RegisterBenchmark(("dropout_apply/n:" + std::to_string(n)).c_str(),
                                 [n](benchmark::State& s) { dropout_apply_case(s, n); })
        ->UseManualTime()->Unit(benchmark::kMicrosecond)->Iterations(short_mode() ? 10 : 100);
  }
}

}  // namespace gesturecl::bench
