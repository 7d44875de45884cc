// Deterministic reductions on the device (kernels/reduce.cl): the sum of n values is split into
// a number of chunks that depends on n alone, each summed in order, then the chunk sums in
// order, so the result has the same bits on every rerun, device and work-group size. Results
// land in a slot of a device buffer: the host reads back only the scalars it logs.
#pragma once

#include "backend/kernel.hpp"

namespace gesturecl::nn {

class Reduce {
 public:
  explicit Reduce(Context& ctx);
  // out[slot] (+)= scale * sum_i in[i] (of in[i]^2 when square) / divisor[0] (null: 1).
  void sum(Buffer<float>& out, int slot, const Buffer<float>& in, int n, float scale = 1.0f,
           const Buffer<float>* divisor = nullptr, bool accumulate = false, bool square = false);
  // out[slot] = the fraction of the n logits on the side of target (1: > 0, 0: <= 0).
  void binary_accuracy(Buffer<float>& out, int slot, const Buffer<float>& logits, int n,
                       float target);
  // The number of chunks of a sum over n values (at most kMaxChunks).
  static int chunks(int n);
  static constexpr int kMaxChunks = 256;

 private:
  Context& ctx_;
  Kernel partial_, final_, accuracy_;
  Buffer<float> partials_, terms_;
};

}  // namespace gesturecl::nn
