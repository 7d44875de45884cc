// Whole training steps at the paper's sizes, timed through the very functions that
// `gesturecl train` runs (train/steps.hpp), on a synthetic batch (normalised speech and motion
// drawn from a unit normal, labels uniform): one classifier step (§4.2, Adam), one MSE
// pretraining step (§5.2, Adam), and a pair of adversarial steps (§7: generate, the four
// discriminators' steps, the generator's step on eq. 3, and the objective step as often as the
// defaults' [train.adversarial] objective_every says: after every step, so a pair holds two;
// the paper's every second step held one), RMSprop as in training (the objective step with its
// own state, the defaults' objective_optimizer). The synthetic batch has no warm-up context
// (P = 0: the generator runs the window's T frames, training's 20 warm-up frames more are not
// timed). B is the config's [train] batch (32) and
// 64; in full mode also "scaling/adversarial_pair/paper/T:<T>/B:<B>", a pair at T 50, 100, 200
// and B 16 to 128 (one iteration each). Besides the device time, wall time and launches of
// every case: host_waits (blocking transfers and finishes per call; a step needs none) and
// device_MiB (the most device memory the case held: the six networks, optimizer states,
// workspaces and the batch). The PyTorch twin of these steps is `scripts/gesturecl_torch.py
// time` (docs/performance-log.md).
//
// The lower-bound peer (onednn_recurrent_ms + onednn_gemm_ms, ratio): one call of the case is
// run under a nn::RecurrentCallLog and a nn::GemmCallLog, and oneDNN's time for the same work
// at the same shapes is summed: for the recurrent passes, forward_training + backward for each
// pass that had a backward and forward_inference for the other forwards (each direction of a
// BiLSTM as a unidirectional LSTM). A backward without weight gradients (a frozen network: the
// discriminators and the classifier in the generator's step) counts that sum less oneDNN's
// matmuls of the two weight gradients at its shapes (dW_ih, dW_hh as TN products over T*B
// rows), since oneDNN's RNN backward always computes them. Every other GEMM (dense layers,
// minibatch discrimination's products) counts as oneDNN's matmul in the same layout. It leaves
// out batch norm, activations, dropout, minibatch discrimination's L1 stage, losses and
// optimizers (no oneDNN peer here), so it is a floor, not a twin; ratio = that sum / our device
// time, each side's best of as many calls, interleaved (bench_util.hpp).
#include <algorithm>
#include <functional>
#include <map>
#include <memory>
#include <tuple>
#include <random>
#include <string>
#include <vector>

#include "bench/bench_util.hpp"
#include "bench/onednn_peer.hpp"
#include "nn/layers/recurrent.hpp"
#include "train/steps.hpp"

namespace gesturecl::bench {

namespace {

config::Config config_with_frames(int T) {
  config::Config c = config::default_config();
  c.networks.frames = T;
  return c;
}

struct StepBench {
  // B sequences of T frames (the paper's 100 unless a scaling case says otherwise).
  StepBench(Context& ctx, int B, int T = 100)
      : config(config_with_frames(T)), nets(ctx, config.networks), batch(ctx) {
    nets.init(1);
    norm.speech_mean.assign(27, 0.0f);
    norm.speech_std.assign(27, 1.0f);
    norm.motion_mean.assign(63, 0.0f);
    norm.motion_std.assign(63, 1.0f);
    data::Batch b;
    b.T = config.networks.frames;
    b.B = B;
    std::mt19937 rng(7);
    std::normal_distribution<float> normal;
    std::uniform_int_distribution<int> label(0, config.networks.phase_classifier.classes - 1);
    b.speech.resize(size_t(b.T) * B * 27);
    b.motion.resize(size_t(b.T) * B * 63);
    b.labels.resize(size_t(b.T) * B);
    for (float& v : b.speech) v = normal(rng);
    for (float& v : b.motion) v = normal(rng);
    for (int& v : b.labels) v = label(rng);
    batch.upload(ctx, b);
    steps = std::make_unique<train::Steps>(ctx, nets, config, norm);
  }
  config::Config config;
  nn::Networks nets;
  data::Normalisation norm;
  train::DeviceBatch batch;
  std::unique_ptr<train::Steps> steps;
};

// The oneDNN floor of one call of `work` (see the top of the file): timers of oneDNN's calls
// for its recurrent passes and its other GEMMs, each with its count. One call of the floor
// (call()) runs every timer once and sums count x seconds; run_device_case interleaves it with
// our iterations, and the parts of its best call are kept for the counters.
struct OnednnFloor {
  std::vector<PeerCall> recurrent, gemm;  // each: its share of one floor call
  double best = 1e30, best_recurrent = 0.0, best_gemm = 0.0;
  double call() {
    double r = 0.0, g = 0.0;
    for (const auto& f : recurrent) r += f();
    for (const auto& f : gemm) g += f();
    if (r + g < best) {
      best = r + g;
      best_recurrent = r;
      best_gemm = g;
    }
    return r + g;
  }
};
std::shared_ptr<OnednnFloor> onednn_floor(Context& ctx, const std::function<void()>& work) {
  auto floor = std::make_shared<OnednnFloor>();
  if (!onednn_available()) return floor;
  struct Passes {
    int forwards = 0, backwards = 0, frozen_backwards = 0;  // frozen: without weight gradients
  };
  std::map<std::tuple<int, int, int, int, int>, Passes> passes;  // gates, T, B, I, H
  std::map<std::tuple<int, int, int, int>, int> products;        // form, M, N, K -> calls
  {
    nn::RecurrentCallLog rnn_log;
    nn::GemmCallLog gemm_log;
    work();
    ctx.finish();
    for (const nn::RecurrentCall& c : rnn_log.calls) {
      Passes& n = passes[{c.gates, c.T, c.B, c.I, c.H}];
      (!c.backward ? n.forwards : c.weight_grads ? n.backwards : n.frozen_backwards) += 1;
    }
    for (const nn::GemmCall& c : gemm_log.calls) ++products[{static_cast<int>(c.form), c.M, c.N, c.K}];
  }
  for (const auto& [shape, n] : passes) {
    const auto [gates, T, B, I, H] = shape;
    const RnnKind kind = gates == 3 ? RnnKind::Gru : RnnKind::Lstm;
    const int backwards = n.backwards + n.frozen_backwards;
    const int forward_only = std::max(0, n.forwards - backwards);
    const PeerCall train = backwards > 0 ? onednn_rnn_peer(kind, true, T, B, I, H) : nullptr;
    const PeerCall infer =
        forward_only + n.frozen_backwards > 0 ? onednn_rnn_peer(kind, false, T, B, I, H) : nullptr;
    PeerCall dw_ih, dw_hh;
    if (n.frozen_backwards > 0) {
      const int GH = gates * H, TB = T * B;
      dw_ih = onednn_matmul_peer(1, GH, I, TB);
      dw_hh = onednn_matmul_peer(1, GH, H, TB);
    }
    floor->recurrent.push_back([n, forward_only, train, infer, dw_ih, dw_hh] {
      const double t = train ? train() : 0.0, i = infer ? infer() : 0.0;
      double seconds = n.backwards * t + forward_only * i;
      if (n.frozen_backwards > 0) seconds += n.frozen_backwards * std::max(i, t - dw_ih() - dw_hh());
      return seconds;
    });
  }
  for (const auto& [shape, n] : products) {
    const auto [form, M, N, K] = shape;
    const PeerCall mm = onednn_matmul_peer(form, M, N, K);
    const int count = n;
    floor->gemm.push_back([mm, count] { return count * mm(); });
  }
  return floor;
}

// Builds a case (the networks, optimizers and batch, owned by the returned work), runs it as a
// device case beside its oneDNN floor and adds device_MiB (the case's peak over what the
// context held before) and the floor's parts of its best call (onednn_recurrent_ms,
// onednn_gemm_ms).
void step_case(benchmark::State& state, const std::function<std::function<void()>(Context&, int)>& build) {
  Context& ctx = bench_context();
  ctx.reset_peak_allocated_bytes();
  const std::uint64_t before = ctx.allocated_bytes();
  const std::function<void()> work = build(ctx, int(state.range(0)));
  const std::shared_ptr<OnednnFloor> floor = onednn_floor(ctx, work);
  const bool has_floor = !floor->recurrent.empty() || !floor->gemm.empty();
  run_device_case(state, 0.0, work, has_floor ? PeerCall([floor] { return floor->call(); }) : nullptr);
  state.counters.erase("GFLOP/s");
  state.counters.erase("peer_GFLOP/s");
  if (has_floor) {
    state.counters["onednn_recurrent_ms"] = floor->best_recurrent * 1e3;
    state.counters["onednn_gemm_ms"] = floor->best_gemm * 1e3;
  }
  state.counters["device_MiB"] = double(ctx.peak_allocated_bytes() - before) / double(1 << 20);
}

void classifier_step_case(benchmark::State& state) {
  step_case(state, [](Context& ctx, int B) {
    auto s = std::make_shared<StepBench>(ctx, B);
    auto opt = std::make_shared<nn::Adam>(ctx, s->nets.phase_classifier.params(), 1e-3f);
    auto step = std::make_shared<std::uint32_t>(0);
    return std::function<void()>([=] { s->steps->classifier_step(*opt, s->batch, {1, (*step)++, 0}, nullptr); });
  });
}

void mse_step_case(benchmark::State& state) {
  step_case(state, [](Context& ctx, int B) {
    auto s = std::make_shared<StepBench>(ctx, B);
    auto opt = std::make_shared<nn::Adam>(ctx, s->nets.generator.params(), 1e-3f);
    auto step = std::make_shared<std::uint32_t>(0);
    return std::function<void()>([=] { s->steps->mse_step(s->nets.generator, *opt, s->batch, {1, (*step)++, 0}); });
  });
}

struct AdversarialState {
  std::shared_ptr<StepBench> s;
  std::unique_ptr<nn::RmsProp> gen, objective;
  std::array<std::unique_ptr<nn::RmsProp>, train::kAdversaries> disc;
  std::array<nn::Optimizer*, train::kAdversaries> disc_ptrs{};
  std::array<float, train::kAdversaries> weights{};
  long step = 0;
};

// A pair of adversarial steps at B = state.range(0) and T frames.
void adversarial_pair_case(benchmark::State& state, int T) {
  step_case(state, [T](Context& ctx, int B) {
    auto a = std::make_shared<AdversarialState>();
    a->s = std::make_shared<StepBench>(ctx, B, T);
    const auto& c = a->s->config.train.adversarial;
    a->s->nets.generator.set_stage(true);
    a->gen = std::make_unique<nn::RmsProp>(ctx, a->s->nets.generator.params(), c.generator_learning_rate);
    if (c.objective_optimizer == config::AdversarialConfig::ObjectiveOptimizer::Own) {
      a->objective = std::make_unique<nn::RmsProp>(ctx, a->s->nets.generator.params(), c.generator_learning_rate);
    }
    for (int k = 0; k < train::kAdversaries; ++k) {
      a->disc[size_t(k)] = std::make_unique<nn::RmsProp>(
          ctx, a->s->steps->discriminator(train::Adversary(k)).params(), c.discriminator_learning_rate);
      a->disc_ptrs[size_t(k)] = a->disc[size_t(k)].get();
    }
    a->weights = train::adversarial_weights(c, {true, true, true, true});
    return std::function<void()>([a] {
      for (int i = 0; i < 2; ++i)
        a->s->steps->adversarial_step(a->s->nets.generator, *a->gen, a->disc_ptrs, a->s->batch, a->weights, a->step++,
                                      a->objective.get());
    });
  });
}

}  // namespace

void register_training_step_benchmarks() {
  const int iterations = short_mode() ? 2 : 10;
  benchmark::RegisterBenchmark("train_step/classifier/paper", classifier_step_case)
      ->Arg(32)->ArgName("B")->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(iterations);
  benchmark::RegisterBenchmark("train_step/mse_pretrain/paper", mse_step_case)
      ->Arg(32)->ArgName("B")->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(iterations);
  auto* adv = benchmark::RegisterBenchmark("train_step/adversarial_pair/paper",
                                           [](benchmark::State& s) { adversarial_pair_case(s, 100); })
                  ->Arg(32)->ArgName("B")->UseManualTime()->Unit(benchmark::kMillisecond)
                  ->Iterations(short_mode() ? 1 : 5);
  if (short_mode()) return;
  adv->Arg(64);
  // How a pair's cost grows with T and B (full mode only), beside its oneDNN floor; the
  // minibatch discriminator's input is all T frames, so its weight grows with T.
  for (const int T : {50, 100, 200}) {
    const std::string name = "scaling/adversarial_pair/paper/T:" + std::to_string(T);
    benchmark::RegisterBenchmark(name.c_str(), [T](benchmark::State& s) { adversarial_pair_case(s, T); })
        ->Arg(16)->Arg(32)->Arg(64)->Arg(128)->ArgName("B")->UseManualTime()
        ->Unit(benchmark::kMillisecond)->Iterations(1);
  }
}

}  // namespace gesturecl::bench
