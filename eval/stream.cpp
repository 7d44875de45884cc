#include "eval/stream.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gesturecl::eval {

GenerationStream::GenerationStream(Context& ctx, Model& model, int fps, const std::string& source)
    : ctx_(ctx),
      model_(model),
      fps_(fps),
      source_(source),
      S_(model.generator->input_features()),
      V_(model.generator->output_features()),
      half_(model.config.speech_frames.mode == config::SpeechFrames::Mean ? model.config.speech_frames.window / 2 : 0),
      features_(model.config.features, source),
      state_(ctx, 1) {
  if (fps != 100 && fps != 20) throw data::DataError("--fps must be 100 or 20, got " + std::to_string(fps));
}

double GenerationStream::lookahead_seconds() const {
  const config::FeatureConfig& c = model_.config.features;
  const double frame = double(c.hop) / c.sample_rate;  // 100 fps
  double s = double(data::FeatureStream::lookahead_samples(c)) / c.sample_rate + half_ * frame;
  if (fps_ == 100) s += 9 * frame;  // frame 5k + 1 waits for stream frame k + 2 (100 fps frame 5k + 10)
  return s;
}

void GenerationStream::push(const float* samples, size_t n) {
  if (finished_) throw std::logic_error("GenerationStream::push after finish");
  features_.push(samples, n);
  run_generator(false);
}

void GenerationStream::finish() {
  if (finished_) return;
  features_.finish();
  finished_ = true;
  run_generator(true);
}

void GenerationStream::run_generator(bool finished) {
  feat_count_ += features_.take(feats_);
  const int step = 5;  // 100 fps -> 20 fps, offset 0 (as generate_streams)
  // The 20 fps frames whose speech window is final: 100 fps frames up to 5s + half, or all at the end.
  const int total = finished ? stream_frames(feat_count_) : 0;
  int ready = stream_next_;
  while (finished ? ready < total : step * ready + half_ < feat_count_) ++ready;
  const int n = ready - stream_next_;
  if (n > 0) {
    const data::Normalisation& z = model_.normalisation;
    const int W = 2 * half_ + 1;
    std::vector<float> x(size_t(n) * S_), rows(size_t(W) * S_), frame(static_cast<size_t>(S_));
    for (int i = 0; i < n; ++i) {
      const int f = step * (stream_next_ + i);
      // The window's rows, clamped to the recording as speech_frame clamps them (offline knows
      // its last frame; here it is known once finished, and never reached before).
      for (int d = -half_; d <= half_; ++d) {
        const int g = std::clamp(f + d, 0, feat_count_ - 1);
        std::copy(feats_.begin() + long(size_t(g - feat_base_) * S_), feats_.begin() + long(size_t(g - feat_base_ + 1) * S_),
                  rows.begin() + long(size_t(d + half_) * S_));
      }
      data::speech_frame(rows, W, S_, half_, model_.config.speech_frames, frame.data());
      for (int j = 0; j < S_; ++j) x[size_t(i) * S_ + j] = z.speech(frame[size_t(j)], j);
    }
    nn::Generator& g = *model_.generator;
    g.forward(Buffer<float>(ctx_, x), n, 1, false, {}, 0, has_state_ ? &state_ : nullptr);
    g.final_state(state_);
    has_state_ = true;
    const std::vector<float> y = g.output().download();
    for (int i = 0; i < n; ++i) {
      for (int v = 0; v < V_; ++v) {
        const float value = z.motion_value(y[size_t(i) * V_ + v], v);
        if (!std::isfinite(value)) {
          throw std::runtime_error(source_ + ": the generator's output at 20 fps frame " + std::to_string(stream_next_ + i) +
                                   ", value " + std::to_string(v) + " is " + std::to_string(value) +
                                   ", not a finite number (a fault of the device or driver, or a damaged model, " +
                                   model_.path + ")");
        }
        ys_.push_back(value);
      }
    }
    stream_next_ = ready;
    // Features no later 20 fps frame reads: before 100 fps frame 5 * stream_next_ - half.
    const int keep = std::max(0, std::min(feat_count_, step * stream_next_ - half_));
    if (keep - feat_base_ > 4096) {
      feats_.erase(feats_.begin(), feats_.begin() + long(size_t(keep - feat_base_) * S_));
      feat_base_ = keep;
    }
  }
  interpolate(finished);
}

void GenerationStream::interpolate(bool finished) {
  const int known = stream_next_;  // 20 fps frames computed
  const auto frame = [this](int k) { return &ys_[size_t(k - ys_base_) * V_]; };
  if (fps_ == 20) {
    for (; out_next_ < known; ++out_next_) out_.insert(out_.end(), frame(out_next_), frame(out_next_) + V_);
  } else {
    const int step = 5;
    // Before the end, T is not known: any value past the frames read keeps the spline off its ends.
    const int T = finished ? known : known + 3;
    const int last = finished ? (known > 0 ? step * (known - 1) + 1 : 0) : 0;
    std::vector<float> row(static_cast<size_t>(V_));
    for (;; ++out_next_) {
      const int k = out_next_ / step, r = out_next_ % step;
      if (finished ? out_next_ >= last : (r == 0 ? k >= known : k + 2 >= known)) break;
      data::interpolate_frame(frame, T, V_, step, out_next_, row.data());
      out_.insert(out_.end(), row.begin(), row.end());
    }
  }
  // Stream frames no later output frame reads: before out_next_ / 5 - 1 (frames 0 and 1 stay
  // while the first ones, which extend the start, are not out).
  const int keep = std::max(0, (fps_ == 20 ? out_next_ : out_next_ / 5 - 1));
  if (keep - ys_base_ > 256) {
    ys_.erase(ys_.begin(), ys_.begin() + long(size_t(keep - ys_base_) * V_));
    ys_base_ = keep;
  }
}

int GenerationStream::take(std::vector<float>& out) {
  const int n = int(out_.size() / size_t(V_));
  out.insert(out.end(), out_.begin(), out_.end());
  out_.clear();
  out_frames_ += n;
  return n;
}

}  // namespace gesturecl::eval
