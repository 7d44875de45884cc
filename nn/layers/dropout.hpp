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

// Element dropout as a layer (Keras' Dropout: a new mask per element and step, inverted
// scaling). In training with p > 0 it writes x * mask into its own buffer; otherwise it is the
// identity and forward() returns x itself (no copy, no launch).
class DropoutLayer {
 public:
  explicit DropoutLayer(Context& ctx);
  float p = 0.0f;  // drop probability
  // x (n) -> the output (x itself when inactive). Keeps the mask for backward.
  const Buffer<float>& forward(const Buffer<float>& x, int n, bool train, RngKey key);
  // dy (n) -> dx = dy * mask, in the layer's own buffer; when the last forward was inactive, dy
  // itself (no copy, no launch). The result is valid until the next backward.
  const Buffer<float>& backward(const Buffer<float>& dy);
  // Whether the last forward dropped anything.
  bool active() const { return active_; }

 private:
  Context& ctx_;
  Dropout drop_;
  bool active_ = false;
  int n_ = 0;
  Buffer<float> mask_, out_, dx_;
};

}  // namespace gesturecl::nn
