// recurrent_bench: the layers of nn/layers/recurrent.hpp — LSTM, bidirectional LSTM and GRU —
// forward and forward+backward at T = 100, I = H = 256,
// batch 32, 64 and 128 (the shapes; the networks' recurrent layers are of this order),
// and in full mode forward+backward over T 50-200 x B 16-128 ("scaling/..."),
// beside oneDNN's RNN primitives on the same shapes (bench/onednn_peer.hpp). The launches
// counter is the number of kernel launches per call (the host never waits inside the loop).
#include <iostream>
#include <memory>
#include <vector>

#include "bench/bench_util.hpp"
#include "bench/flops.hpp"
#include "bench/onednn_peer.hpp"
#include "nn/layers/gru.hpp"
#include "nn/layers/lstm.hpp"

namespace gesturecl::bench {

namespace {

constexpr int kI = 256, kH = 256;

void fill_params(nn::Recurrent& layer) {
  for (nn::Param* p : layer.params()) p->value.upload(std::vector<float>(p->count(), 0.01f));
}

void recurrent_case(benchmark::State& state, RnnKind kind, bool train, int T, int B) {
  Context& ctx = bench_context();
  const int D = kind == RnnKind::BiLstm ? 2 : 1, G = kind == RnnKind::Gru ? 3 : 4;
  Buffer<float> x(ctx, std::vector<float>(size_t(T) * B * kI, 0.1f));
  Buffer<float> out(ctx, size_t(T) * B * D * kH), dout(ctx, std::vector<float>(size_t(T) * B * D * kH, 0.01f));
  Buffer<float> dx(ctx, size_t(T) * B * kI);
  std::unique_ptr<nn::Lstm> lstm;
  std::unique_ptr<nn::BiLstm> bilstm;
  std::unique_ptr<nn::Gru> gru;
  if (kind == RnnKind::Lstm) { lstm = std::make_unique<nn::Lstm>(ctx, "lstm", kI, kH); fill_params(*lstm); }
  if (kind == RnnKind::BiLstm) {
    bilstm = std::make_unique<nn::BiLstm>(ctx, "bilstm", kI, kH);
    fill_params(bilstm->forward_direction());
    fill_params(bilstm->reverse_direction());
  }
  if (kind == RnnKind::Gru) { gru = std::make_unique<nn::Gru>(ctx, "gru", kI, kH); fill_params(*gru); }
  const auto work = [&] {
    if (lstm) {
      lstm->forward(x, T, B, {&out, kH, 0}, nullptr, nullptr, train);
      if (train) lstm->backward({&dout, kH, 0}, nullptr, nullptr, &dx, false);
    } else if (bilstm) {
      bilstm->forward(x, T, B, out, train);
      if (train) bilstm->backward(&dout, nullptr, nullptr, &dx);
    } else {
      gru->forward(x, T, B, {&out, kH, 0}, nullptr, train);
      if (train) gru->backward({&dout, kH, 0}, nullptr, &dx, false);
    }
  };
  const double flops = D * (rnn_forward_flops(G, T, B, kI, kH) + (train ? rnn_backward_flops(G, T, B, kI, kH) : 0.0));
  const PeerCall peer = onednn_rnn_peer(kind, train, T, B, kI, kH);
  run_device_case(state, flops, work, peer);
}

}  // namespace

void register_recurrent_benchmarks() {
  if (!onednn_available()) std::cerr << "oneDNN not found at build time: the recurrent cases run without their peer\n";
  const struct { const char* name; RnnKind kind; } kinds[] = {
      {"lstm", RnnKind::Lstm}, {"bilstm", RnnKind::BiLstm}, {"gru", RnnKind::Gru}};
  for (const auto& k : kinds) {
    for (const bool train : {false, true}) {
      for (const int B : {32, 64, 128}) {
        if (short_mode() && B != 64) continue;
        const std::string name = std::string(k.name) + (train ? "_forward_backward" : "_forward") +
                                 "/T100_I256_H256/B:" + std::to_string(B);
        const RnnKind kind = k.kind;
        benchmark::RegisterBenchmark(name.c_str(), [kind, train, B](benchmark::State& s) { recurrent_case(s, kind, train, 100, B); })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond)
            ->Iterations(short_mode() ? 1 : 3);
      }
    }
  }
  // How the cost grows with T and B (full mode only): forward+backward at T 50, 100, 200 and
  // B 16 to 128, each beside oneDNN.
  if (short_mode()) return;
  for (const auto& k : kinds) {
    for (const int T : {50, 100, 200}) {
      for (const int B : {16, 32, 64, 128}) {
        const std::string name = std::string("scaling/") + k.name + "_forward_backward/I256_H256/T:" +
                                 std::to_string(T) + "/B:" + std::to_string(B);
        const RnnKind kind = k.kind;
        benchmark::RegisterBenchmark(name.c_str(), [kind, T, B](benchmark::State& s) { recurrent_case(s, kind, true, T, B); })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond)
            ->Iterations(2);
      }
    }
  }
}

}  // namespace gesturecl::bench
