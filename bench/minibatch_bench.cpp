// Minibatch discrimination forward+backward at the minibatch discriminator's shapes: batch 32,
// 100 frames x 63 values flattened (A = 6300), 300 kernels x 5 dimensions. No peer library
// implements it; the figure stands alone.
#include <vector>

#include "bench/bench_util.hpp"
#include "bench/flops.hpp"
#include "nn/minibatch.hpp"

namespace gesturecl::bench {

namespace {
void minibatch_case(benchmark::State& state) {
  constexpr int N = 32, A = 6300, K = 300, C = 5;
  Context& ctx = bench_context();
  nn::MinibatchDiscrimination mbd(ctx, "minibatch", A, K, C);
  mbd.weight.value.upload(std::vector<float>(size_t(A) * K * C, 1e-3f));
  Buffer<float> x(ctx, std::vector<float>(size_t(N) * A, 0.1f)), out(ctx, size_t(N) * (A + K));
  Buffer<float> dout(ctx, std::vector<float>(size_t(N) * (A + K), 0.01f)), dx(ctx, size_t(N) * A);
  run_device_case(state, minibatch_forward_flops(N, A, K, C) + minibatch_backward_flops(N, A, K, C), [&] {
    mbd.forward(x, N, out);
    mbd.backward(dout, &dx);
  });
}
}  // namespace

void register_minibatch_benchmarks() {
  benchmark::RegisterBenchmark("minibatch_forward_backward/N32_A6300_K300_C5", minibatch_case)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond)
      ->Iterations(short_mode() ? 2 : 10);
}

}  // namespace gesturecl::bench
