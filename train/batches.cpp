#include "train/batches.hpp"

#include <random>

namespace gesturecl::train {

namespace {
bool annotated(const data::Window& w, const std::vector<data::PreparedTake>& takes, const data::WindowOptions& o) {
  const data::PreparedTake& t = takes[size_t(w.take)];
  for (int k = 0; k < o.frames; ++k) {
    const size_t f = size_t(w.offset + o.step * (w.start + k));
    if (f < t.phase6.size() && t.phase6[f] >= 0) return true;
  }
  return false;
}
}  // namespace

BatchList training_batches(const std::vector<data::PreparedTake>& takes, const std::vector<data::Segment>& validation,
                           int B, int T, bool annotated_only) {
  data::WindowOptions o;
  o.frames = T;
  BatchList all = data::make_batches(data::make_windows(takes, validation, data::Split::Train, o), B, o);
  if (!annotated_only) return all;
  BatchList out;
  for (auto& b : all) {
    bool any = false;
    for (const data::Window& w : b) any = any || annotated(w, takes, o);
    if (any) out.push_back(std::move(b));
  }
  return out;
}

BatchList validation_batches(const std::vector<data::PreparedTake>& takes,
                             const std::vector<data::Segment>& validation, int B, int T) {
  data::WindowOptions o;
  o.frames = T;
  const std::vector<data::Window> windows = data::make_windows(takes, validation, data::Split::Validation, o);
  BatchList out;
  for (size_t i = 0; i < windows.size(); i += size_t(B)) {
    out.emplace_back(windows.begin() + long(i), windows.begin() + long(std::min(windows.size(), i + size_t(B))));
  }
  return out;
}

BatchOrder::BatchOrder(std::size_t count, std::uint64_t seed, std::uint32_t stage)
    : count_(count), seed_(seed), stage_(stage) {}

std::size_t BatchOrder::at(long step) {
  const long epoch = step / long(count_);
  if (epoch != epoch_) {
    // splitmix-style mixing of (seed, stage, epoch) into one 64-bit seed.
    std::uint64_t z = seed_ * 0x9E3779B97F4A7C15ull + (std::uint64_t(stage_) << 32) + std::uint64_t(epoch);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    std::mt19937_64 rng(z ^ (z >> 31));
    perm_.resize(count_);
    for (std::size_t i = 0; i < count_; ++i) perm_[i] = i;
    for (std::size_t i = count_; i > 1; --i) std::swap(perm_[i - 1], perm_[rng() % i]);
    epoch_ = epoch;
  }
  return perm_[std::size_t(step % long(count_))];
}

void DeviceBatch::upload(Context& ctx, const data::Batch& b) {
  T = b.T;
  B = b.B;
  P = b.P;
  if (P > 0) {
    if (context.size() != b.context.size()) context = Buffer<float>(ctx, b.context.size());
    context.upload(b.context);
  }
  if (speech.size() != b.speech.size()) speech = Buffer<float>(ctx, b.speech.size());
  if (motion.size() != b.motion.size()) motion = Buffer<float>(ctx, b.motion.size());
  if (labels.size() != b.labels.size()) labels = Buffer<int>(ctx, b.labels.size());
  speech.upload(b.speech);
  motion.upload(b.motion);
  labels.upload(b.labels);
}

}  // namespace gesturecl::train
