// Minibatch discrimination forward+backward at the minibatch discriminator's shapes: batch 32,
// 100 frames x 63 values flattened (A = 6300), 300 kernels x 5 dimensions; and the whole
// minibatch discriminator (the layer, its two feed-forward layers and the output) at the
// paper's sizes. No peer library implements it; the figures stand alone.
#include <vector>

#include "bench/bench_util.hpp"
#include "bench/flops.hpp"
#include "nn/layers/minibatch.hpp"
#include "nn/networks/minibatch_discriminator.hpp"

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
// The network at the paper's sizes (config/networks.hpp defaults), training mode (dropout
// on), the gradient to its input too (as when the generator learns through it).
void minibatch_discriminator_case(benchmark::State& state) {
  constexpr int B = 32;
  Context& ctx = bench_context();
  const config::NetworksConfig paper;
  const auto& c = paper.minibatch_discriminator;
  const int T = paper.frames, A = T * c.features;
  nn::MinibatchDiscriminator d(ctx, c, T);
  d.init(1);
  Buffer<float> x(ctx, std::vector<float>(size_t(T) * B * c.features, 0.1f)), dx(ctx, size_t(T) * B * c.features);
  Buffer<float> dlogits(ctx, std::vector<float>(B, 0.01f));
  // Dense forward 1 product, backward 2 (dW and dx); the output layer is negligible.
  const double dense = 3.0 * (gemm_flops(B, c.dense, A + c.kernels) + gemm_flops(B, c.hidden, c.dense));
  std::uint32_t step = 0;
  run_device_case(state, minibatch_forward_flops(B, A, c.kernels, c.dims) +
                             minibatch_backward_flops(B, A, c.kernels, c.dims) + dense, [&] {
    d.forward(x, T, B, true, {1, step++, 0});
    d.backward(dlogits, &dx);
  });
}
}  // namespace

void register_minibatch_benchmarks() {
  benchmark::RegisterBenchmark("minibatch_discriminator_forward_backward/paper/B:32", minibatch_discriminator_case)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond)
      ->Iterations(short_mode() ? 2 : 10);
  benchmark::RegisterBenchmark("minibatch_forward_backward/N32_A6300_K300_C5", minibatch_case)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond)
      ->Iterations(short_mode() ? 2 : 10);
}

}  // namespace gesturecl::bench
