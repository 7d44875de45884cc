// The batches a training stage draws (paper §3.1, §4.2, §7.2), on the host and on the device:
//   - training batches: B consecutive 5 s windows of one take and offset (the continuity
//     penalty compares neighbours), from the training split;
//   - classifier batches: the same, keeping only batches with annotated frames;
//   - validation batches: the validation windows in order, B at a time (the last one may be
//     shorter; nothing there needs neighbours);
//   - the order of a stage's batches: a permutation per epoch drawn from (seed, stage, epoch),
//     so the batch of step s is a function of s alone and a resumed run needs no stored order.
#pragma once

#include <cstdint>
#include <vector>

#include "backend/buffer.hpp"
#include "data/windows.hpp"

namespace gesturecl::train {

using BatchList = std::vector<std::vector<data::Window>>;

BatchList training_batches(const std::vector<data::PreparedTake>& takes, const std::vector<data::Segment>& validation,
                           int B, int T, bool annotated_only);
BatchList validation_batches(const std::vector<data::PreparedTake>& takes,
                             const std::vector<data::Segment>& validation, int B, int T);

// Which batch step s of a stage uses: epoch s / count, position s % count of that epoch's
// permutation (Fisher-Yates over std::mt19937_64 seeded from seed, stage and epoch).
class BatchOrder {
 public:
  BatchOrder(std::size_t count, std::uint64_t seed, std::uint32_t stage);
  std::size_t at(long step);

 private:
  std::size_t count_;
  std::uint64_t seed_;
  std::uint32_t stage_;
  long epoch_ = -1;
  std::vector<std::size_t> perm_;
};

// A batch on the device, time-major: speech (T, B, 27), motion (T, B, 63), labels (T, B) of the
// classifier's class scheme (-1 unannotated); normalised. With warm-up P > 0, context (P + T,
// B, 27) is what the generator reads (data::Batch); generator_input() is it, or speech.
struct DeviceBatch {
  explicit DeviceBatch(Context& ctx) : speech(ctx, 1), motion(ctx, 1), context(ctx, 1), labels(ctx, 1) {}
  void upload(Context& ctx, const data::Batch& b);
  const Buffer<float>& generator_input() const { return P > 0 ? context : speech; }
  int T = 0, B = 0, P = 0;
  Buffer<float> speech, motion, context;
  Buffer<int> labels;
};

}  // namespace gesturecl::train
