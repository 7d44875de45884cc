#include "data/windows.hpp"

#include "config/config.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace gesturecl::data {

namespace {
constexpr int kSpeech = 27, kMotion = 63;

bool in_segment(const std::vector<Segment>& segs, int take, int a, int b, bool whole) {
  for (const Segment& s : segs) {
    if (s.take != take) continue;
    if (whole ? (a >= s.start && b <= s.end) : (a < s.end && b > s.start)) return true;
  }
  return false;
}
}  // namespace

namespace {
// Runs of frames [start, end) of a take from which a segment may be drawn: its annotated runs
// (paper §4.2: the validation data comes out of the annotated minutes), or the whole take when
// `annotated_only` is false.
std::vector<std::pair<int, int>> eligible_runs(const PreparedTake& take, bool annotated_only) {
  std::vector<std::pair<int, int>> runs;
  if (!annotated_only) {
    runs.emplace_back(0, take.frames);
    return runs;
  }
  int start = -1;
  for (int f = 0; f <= take.frames; ++f) {
    const bool annotated = f < take.frames && size_t(f) < take.phase6.size() && take.phase6[size_t(f)] != kUnannotated;
    if (annotated && start < 0) start = f;
    if (!annotated && start >= 0) {
      runs.emplace_back(start, f);
      start = -1;
    }
  }
  return runs;
}
}  // namespace

std::vector<Segment> choose_validation(const std::vector<PreparedTake>& takes, int count, double seconds,
                                       std::uint64_t seed) {
  const int len = static_cast<int>(std::lround(seconds * 100.0));
  bool any_annotated = false;
  for (const PreparedTake& t : takes) any_annotated = any_annotated || t.annotated_frames() > 0;
  // Every start position a segment may take: within one eligible run of one take.
  struct Run {
    int take, start, end;
  };
  std::vector<Run> runs;
  long total = 0;
  for (size_t t = 0; t < takes.size(); ++t) {
    for (const auto& [a, b] : eligible_runs(takes[t], any_annotated)) {
      if (b - a >= len) {
        runs.push_back({static_cast<int>(t), a, b});
        total += b - a - len + 1;
      }
    }
  }
  std::vector<Segment> out;
  if (runs.empty()) return out;
  // Validation never takes more than half of the frames: training keeps the rest.
  long all_frames = 0;
  for (const PreparedTake& t : takes) all_frames += t.frames;
  const int most = static_cast<int>(std::min<long>(count, all_frames / 2 / len));
  std::mt19937_64 rng(seed);
  for (int attempt = 0; attempt < 1000 && int(out.size()) < most; ++attempt) {
    // A start uniform over all eligible start positions.
    long pick = static_cast<long>(rng() % static_cast<std::uint64_t>(total));
    for (const Run& r : runs) {
      const long n = r.end - r.start - len + 1;
      if (pick < n) {
        const Segment s{r.take, r.start + static_cast<int>(pick), r.start + static_cast<int>(pick) + len};
        if (!in_segment(out, r.take, s.start, s.end, false)) out.push_back(s);
        break;
      }
      pick -= n;
    }
  }
  std::sort(out.begin(), out.end(), [](const Segment& a, const Segment& b) {
    return a.take != b.take ? a.take < b.take : a.start < b.start;
  });
  return out;
}

Normalisation compute_normalisation(const std::vector<PreparedTake>& takes, const std::vector<Segment>& validation) {
  std::vector<double> s_sum(kSpeech), s_sq(kSpeech), m_sum(kMotion), m_sq(kMotion);
  double n = 0;
  for (size_t t = 0; t < takes.size(); ++t) {
    for (int f = 0; f < takes[t].frames; ++f) {
      if (in_segment(validation, int(t), f, f + 1, false)) continue;
      for (int k = 0; k < kSpeech; ++k) {
        const double v = takes[t].speech[size_t(f) * kSpeech + k];
        s_sum[size_t(k)] += v;
        s_sq[size_t(k)] += v * v;
      }
      for (int k = 0; k < kMotion; ++k) {
        const double v = takes[t].motion[size_t(f) * kMotion + k];
        m_sum[size_t(k)] += v;
        m_sq[size_t(k)] += v * v;
      }
      n += 1;
    }
  }
  if (n == 0) throw DataError("normalisation: no training frames (all in validation?)");
  Normalisation z;
  const auto fill = [n](const std::vector<double>& sum, const std::vector<double>& sq, std::vector<float>& mean,
                        std::vector<float>& sd) {
    for (size_t k = 0; k < sum.size(); ++k) {
      const double m = sum[k] / n, var = std::max(0.0, sq[k] / n - m * m);
      mean.push_back(static_cast<float>(m));
      sd.push_back(std::sqrt(var) < 1e-6 ? 1.0f : static_cast<float>(std::sqrt(var)));
    }
  };
  fill(s_sum, s_sq, z.speech_mean, z.speech_std);
  fill(m_sum, m_sq, z.motion_mean, z.motion_std);
  return z;
}

std::vector<Window> make_windows(const std::vector<PreparedTake>& takes, const std::vector<Segment>& validation,
                                 Split split, const WindowOptions& o) {
  std::vector<Window> out;
  for (size_t t = 0; t < takes.size(); ++t) {
    for (int off = 0; off < o.step; ++off) {
      const int frames20 = takes[t].frames > off ? (takes[t].frames - off + o.step - 1) / o.step : 0;
      for (int start = 0; start + o.frames <= frames20; start += o.frames) {
        // 100 fps frames the window covers: off + step * [start, start + frames - 1].
        const int a = off + o.step * start, b = off + o.step * (start + o.frames - 1) + 1;
        const bool val = in_segment(validation, int(t), a, b, true);
        const bool touches = in_segment(validation, int(t), a, b, false);
        if ((split == Split::Validation && val) || (split == Split::Train && !touches)) {
          out.push_back({static_cast<int>(t), off, start});
        }
      }
    }
  }
  return out;
}

std::vector<std::vector<Window>> make_batches(const std::vector<Window>& windows, int B, const WindowOptions& o) {
  std::vector<std::vector<Window>> out;
  std::vector<Window> run;
  for (const Window& w : windows) {
    const bool follows = !run.empty() && run.back().take == w.take && run.back().offset == w.offset &&
                         w.start == run.back().start + o.frames;
    if (!run.empty() && !follows) run.clear();
    run.push_back(w);
    if (int(run.size()) == B) {
      out.push_back(run);
      run.clear();
    }
  }
  return out;
}

void speech_frame(const std::vector<float>& features, int frames, int S, int f, config::SpeechFrames how, float* out) {
  if (how.mode == config::SpeechFrames::Pick) {
    std::copy(features.begin() + long(size_t(f) * S), features.begin() + long(size_t(f + 1) * S), out);
    return;
  }
  const int half = how.window / 2;
  for (int k = 0; k < S; ++k) out[k] = 0.0f;
  const float w = 1.0f / float(2 * half + 1);
  for (int d = -half; d <= half; ++d) {
    const float* row = &features[size_t(std::clamp(f + d, 0, frames - 1)) * S];
    for (int k = 0; k < S; ++k) out[k] += w * row[k];
  }
}

Batch fill_batch(const std::vector<Window>& batch, const std::vector<PreparedTake>& takes,
                 const Normalisation& z, int classes, const WindowOptions& o) {
  Batch out;
  out.T = o.frames;
  out.B = static_cast<int>(batch.size());
  out.P = o.warmup;
  const int T = out.T, B = out.B, P = out.P;
  out.speech.resize(size_t(T) * B * kSpeech);
  out.motion.resize(size_t(T) * B * kMotion);
  out.labels.resize(size_t(T) * B);
  if (P > 0) out.context.resize(size_t(P + T) * B * kSpeech);
  float frame[kSpeech];
  for (int b = 0; b < B; ++b) {
    const Window& w = batch[size_t(b)];
    const PreparedTake& take = takes[size_t(w.take)];
    const std::vector<int>& labels = classes == 6 ? take.phase6 : take.phase4;
    for (int t = 0; t < T; ++t) {
      const int f = w.offset + o.step * (w.start + t);
      const size_t row = size_t(t) * B + b;
      speech_frame(take.speech, take.frames, kSpeech, f, o.speech, frame);
      for (int k = 0; k < kSpeech; ++k) out.speech[row * kSpeech + k] = z.speech(frame[k], int(k));
      for (int k = 0; k < kMotion; ++k) {
        out.motion[row * kMotion + k] = z.motion(take.motion[size_t(f) * kMotion + k], int(k));
      }
      out.labels[row] = labels[size_t(f)];
    }
    for (int t = -P; t < T && P > 0; ++t) {
      const int f = w.offset + o.step * std::max(w.start + t, 0);
      const size_t row = size_t(t + P) * B + b;
      speech_frame(take.speech, take.frames, kSpeech, f, o.speech, frame);
      for (int k = 0; k < kSpeech; ++k) out.context[row * kSpeech + k] = z.speech(frame[k], int(k));
    }
  }
  return out;
}

std::vector<float> interpolate_stream(const std::vector<float>& y, int T, int V, int step) {
  if (T < 1 || V < 1 || step < 1 || y.size() != size_t(T) * V) {
    throw std::invalid_argument("interpolate_stream: " + std::to_string(y.size()) + " values are not " +
                                std::to_string(T) + " frames of " + std::to_string(V));
  }
  const int n = step * (T - 1) + 1;
  std::vector<float> out(size_t(n) * V);
  const auto frame = [&](int k) { return &y[size_t(k) * V]; };
  for (int i = 0; i < n; ++i) interpolate_frame(frame, T, V, step, i, &out[size_t(i) * V]);
  return out;
}

WindowOptions window_options(const config::Config& c) {
  WindowOptions o;
  o.frames = c.networks.frames;
  o.speech = c.speech_frames;
  o.warmup = c.warmup_frames;
  return o;
}

}  // namespace gesturecl::data
