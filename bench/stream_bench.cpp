// Streaming generation (`gesturecl generate MODEL - --stream`, eval/stream.hpp) at the paper's
// sizes: 60 s of speech (a voiced tone gliding in pitch, with noise, at 16 kHz) pushed in pieces
// of `chunk_ms` as a live source gives them, each piece followed by take(); host wall time, as
// the work is the host's features and the device's generator together. Counters:
//   rtf          compute seconds over speech seconds (the real-time factor)
//   latency_ms   the median, over the pieces that complete frames, of the time from a piece's
//                arrival (push) to its frames being out (take); latency_max_ms the worst
//   lookahead_ms the speech after a frame's instant it waits for (the feature window; no
//                computation shortens it)
// Beside it, the offline path on the same samples in the same run (the peer): extract_features
// + generate_streams + interpolate_stream, what `generate` runs after reading the file; ratio =
// offline seconds / streaming seconds (how much of the one-pass speed streaming keeps).
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "bench/bench_util.hpp"
#include "data/features.hpp"
#include "data/windows.hpp"
#include "eval/generate.hpp"
#include "eval/stream.hpp"

namespace gesturecl::bench {

namespace {

constexpr int kRate = 16000;

std::vector<float> speech_like(double seconds) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> noise(-0.03f, 0.03f);
  std::vector<float> x(size_t(seconds * kRate));
  double phase = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = double(i) / kRate, f = 130 + 60 * std::sin(2 * M_PI * 0.4 * t);
    phase += 2 * M_PI * f / kRate;
    const bool voiced = std::sin(2 * M_PI * 1.7 * t) > -0.2;  // syllable-like on/off
    x[i] = float((voiced ? 0.3 * std::sin(phase) + 0.1 * std::sin(3 * phase) : 0.0) + noise(rng));
  }
  return x;
}

eval::Model paper_model(Context& ctx) {
  eval::Model m;
  m.path = "(benchmark model)";
  m.config = config::parse_config("", "<paper defaults>");
  const config::GeneratorConfig& g = m.config.networks.generator;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.5f, 2.0f);
  for (int k = 0; k < g.speech_features; ++k) {
    m.normalisation.speech_mean.push_back(k == g.speech_features - 1 ? 100.0f : 0.0f);
    m.normalisation.speech_std.push_back(k == g.speech_features - 1 ? 60.0f : 10.0f * u(rng));
  }
  for (int k = 0; k < 3 * g.joints; ++k) {
    m.normalisation.motion_mean.push_back(0.0f);
    m.normalisation.motion_std.push_back(5.0f * u(rng));
  }
  m.generator = std::make_unique<nn::Generator>(ctx, g);
  m.generator->init(1);
  return m;
}

void stream_case(benchmark::State& state) {
  const double chunk_ms = double(state.range(0));
  const double seconds = short_mode() ? 20.0 : 60.0;
  Context& ctx = bench_context();
  eval::Model m = paper_model(ctx);
  const std::vector<float> speech = speech_like(seconds);
  const size_t piece = size_t(chunk_ms * kRate / 1000);
  std::vector<double> latency;
  double best = 1e30, lookahead = 0, offline_best = 1e30;
  int frames = 0;
  const auto offline = [&] {
    const data::SpeechFeatures f = [&] {
      data::Audio a;
      a.sample_rate = kRate;
      a.samples = speech;
      return data::extract_features(a, m.config.features);
    }();
    const std::vector<float> y = eval::generate_streams(ctx, *m.generator, m.normalisation, {&f.values}, m.config.speech_frames)[0];
    const std::vector<float> out = data::interpolate_stream(y, eval::stream_frames(f.frames), m.generator->output_features());
    benchmark::DoNotOptimize(out.data());
  };
  offline();  // warm-up: kernels built, buffers sized
  for (auto _ : state) {
    eval::GenerationStream s(ctx, m, 100, "benchmark speech");
    lookahead = s.lookahead_seconds();
    std::vector<float> out;
    std::vector<double> lat;
    double total = 0;
    for (size_t i = 0; i < speech.size(); i += piece) {
      int n = 0;
      const double t = wall_seconds([&] {
        s.push(&speech[i], std::min(piece, speech.size() - i));
        if (i + piece >= speech.size()) s.finish();
        out.clear();
        n = s.take(out);
      });
      total += t;
      if (n > 0) lat.push_back(t);
    }
    frames = s.frames_out();
    state.SetIterationTime(total);
    if (total < best) {
      best = total;
      latency = lat;
    }
    offline_best = std::min(offline_best, wall_seconds(offline));  // the peer, interleaved
  }
  std::sort(latency.begin(), latency.end());
  state.counters["rtf"] = best / seconds;
  state.counters["latency_ms"] = latency.empty() ? 0 : latency[latency.size() / 2] * 1e3;
  state.counters["latency_max_ms"] = latency.empty() ? 0 : latency.back() * 1e3;
  state.counters["lookahead_ms"] = lookahead * 1e3;
  state.counters["frames"] = frames;
  state.counters["best_ms"] = best * 1e3;
  state.counters["peer_ms"] = offline_best * 1e3;
  state.counters["ratio"] = offline_best / best;
}

}  // namespace

void register_stream_benchmarks() {
  for (int chunk : {10, 50}) {
    if (short_mode() && chunk != 10) continue;
    benchmark::RegisterBenchmark("generate_stream/paper/chunk_ms", stream_case)
        ->Arg(chunk)->ArgName("chunk_ms")->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(short_mode() ? 1 : 3);
  }
}

}  // namespace gesturecl::bench
