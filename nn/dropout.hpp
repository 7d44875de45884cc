// Dropout masks from Philox-4x32-10 (kernels/philox.cl, kernels/dropout.cl). A mask element is
// 0 with probability p and 1/(1-p) otherwise (inverted dropout). The random stream of a mask is
// keyed by (seed, step, tensor, element index): the same mask on every device and work-group
// size, reproducible from the seed. Each dropout site owns a distinct tensor id.
#pragma once

#include <cstdint>

#include "backend/kernel.hpp"

namespace gesturecl::nn {

struct RngKey {
  std::uint64_t seed = 0;
  std::uint32_t step = 0;    // training step: a new mask every step
  std::uint32_t tensor = 0;  // dropout site
};

class Dropout {
 public:
  explicit Dropout(Context& ctx);
  // mask[0..n) for drop probability p in [0, 1).
  void mask(Buffer<float>& mask, int n, float p, RngKey key);
  // y (+)= x * mask over T steps of (B*F) values; the mask (B*F) repeats every step. With
  // T = 1 and a mask as large as x it is element dropout (the Dense layers' dropout), forward
  // and backward (dx = dy * mask).
  void apply_seq(Buffer<float>& y, const Buffer<float>& x, const Buffer<float>& mask, int T,
                 int BF, bool accumulate = false);

 private:
  Kernel mask_, apply_seq_;
};

}  // namespace gesturecl::nn
