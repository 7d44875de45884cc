// The generation path (`gesturecl generate`): the generator's forward in inference over 10
// minutes of speech in one pass, T = 12,000 frames at 20 fps and B = 1 (what generate runs at
// 20 fps; at 100 fps it runs B = 5 offsets), at the paper's sizes. Beside it, the oneDNN floor:
// oneDNN's lbr_gru forward_inference at the generator GRU's shape (T 12,000, B 1, I = H = 256),
// measured in the same run; the two dense layers and batch norm are left out of the floor.
// And the GRU layer alone at that shape, against the same oneDNN primitive (a twin), with its
// forward at many steps a launch (the default under B = 4) and at a launch a step.
#include <random>
#include <vector>

#include "bench/bench_util.hpp"
#include "bench/flops.hpp"
#include "bench/onednn_peer.hpp"
#include "nn/networks/generator.hpp"
#include "config/networks.hpp"

namespace gesturecl::bench {

namespace {
constexpr int kFrames = 10 * 60 * 20;  // 10 minutes at 20 fps

std::vector<float> unit_normal(std::size_t n) {
  std::mt19937 rng(11);
  std::normal_distribution<float> normal;
  std::vector<float> v(n);
  for (float& x : v) x = normal(rng);
  return v;
}

void generator_forward_case(benchmark::State& state) {
  const int T = kFrames, B = int(state.range(0));
  Context& ctx = bench_context();
  const config::NetworksConfig paper;
  const auto& c = paper.generator;
  nn::Generator g(ctx, c);
  g.init(1);
  Buffer<float> x(ctx, unit_normal(size_t(T) * B * c.speech_features));
  const double flops = rnn_forward_flops(3, T, B, c.dense, c.gru) +
                       gemm_flops(T * B, c.dense, c.speech_features) + gemm_flops(T * B, 3 * c.joints, c.gru);
  const PeerCall floor = onednn_rnn_peer(RnnKind::Gru, false, T, B, c.dense, c.gru);
  run_device_case(state, flops, [&] { g.forward(x, T, B, false); }, floor);
}

void gru_forward_long_case(benchmark::State& state, int max_steps_per_launch) {
  const int T = kFrames, B = int(state.range(0)), I = 256, H = 256;
  Context& ctx = bench_context();
  nn::Gru gru(ctx, "gru", I, H);
  gru.max_steps_per_launch = max_steps_per_launch;
  for (nn::Param* p : gru.params()) p->value.upload(std::vector<float>(p->count(), 0.01f));
  Buffer<float> x(ctx, std::vector<float>(size_t(T) * B * I, 0.1f)), out(ctx, size_t(T) * B * H);
  const PeerCall peer = onednn_rnn_peer(RnnKind::Gru, false, T, B, I, H);
  run_device_case(state, rnn_forward_flops(3, T, B, I, H),
                  [&] { gru.forward(x, T, B, {&out, H, 0}, nullptr, false); }, peer);
}
}  // namespace

void register_generator_benchmarks() {
  benchmark::RegisterBenchmark("generator_forward/10min_20fps/paper", generator_forward_case)
      ->Arg(1)->ArgName("B")->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(short_mode() ? 1 : 3);
  if (short_mode()) return;
  // Many steps a launch (gru_forward_steps, the default under B = 4) and a launch a step
  // (gru_forward_step, as before it), each beside the same oneDNN primitive.
  benchmark::RegisterBenchmark("gru_forward/T12000_I256_H256", [](benchmark::State& s) { gru_forward_long_case(s, 0); })
      ->Arg(1)->ArgName("B")->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);
  benchmark::RegisterBenchmark("gru_forward/T12000_I256_H256/launch_a_step",
                               [](benchmark::State& s) { gru_forward_long_case(s, 1); })
      ->Arg(1)->ArgName("B")->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);
}

}  // namespace gesturecl::bench
