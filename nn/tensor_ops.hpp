// Layout and reduction helpers on the device (kernels/tensor.cl).
#pragma once

#include "backend/kernel.hpp"

namespace gesturecl::nn {

class TensorOps {
 public:
  explicit TensorOps(Context& ctx);
  // x[0 .. n) = value, on the device.
  void fill(Buffer<float>& x, int n, float value);
  // out (cols, rows) = in (rows, cols)^T; in starts at element in_off with row stride ld_in
  // (ld_in 0 means cols).
  void transpose(Buffer<float>& out, const Buffer<float>& in, int rows, int cols, int in_off = 0,
                 int ld_in = 0);
  // out[j] = beta * out[j] + sum_r in[r, j]; deterministic (rows added in order). out2, when
  // given, receives the same (one pass over in for two equal gradients).
  void sum_rows(Buffer<float>& out, const Buffer<float>& in, int rows, int cols, float beta,
                Buffer<float>* out2 = nullptr);
  // out[r * ld_out + out_off + c] (+)= in[r * ld_in + in_off + c] for a (rows, cols) block.
  void copy_block(Buffer<float>& out, int out_off, int ld_out, const Buffer<float>& in,
                  int in_off, int ld_in, int rows, int cols, bool accumulate = false);

 private:
  Kernel fill_, transpose_, sum_rows_, copy_block_;
};

}  // namespace gesturecl::nn
