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
  // out (cols, rows), from element out_off on, = the (rows, cols) matrix in (element in_off on,
  // row stride ld_in, or cols when 0) transposed.
  void transpose(Buffer<float>& out, const Buffer<float>& in, int rows, int cols, int in_off = 0,
                 int ld_in = 0, int out_off = 0);
  // out[j] = beta * out[j] + sum_r in[r, j]; deterministic (a fixed order). out2, when
  // given, receives the same (one pass over in for two equal gradients). From 2 x
  // kSumRowsBlock rows, blocks of kSumRowsBlock rows are summed first (sum_row_blocks, in
  // order, over 256 consecutive columns a work-item) and then the blocks' sums in order:
  // 3200 x 1024 took 1.1-1.2 ms as one pass of sixteen columns a work-item down all rows,
  // 0.35-0.57 ms in two (five alternating runs; blocks of 64 and 256 rows no different).
  void sum_rows(Buffer<float>& out, const Buffer<float>& in, int rows, int cols, float beta,
                Buffer<float>* out2 = nullptr);
  static constexpr int kSumRowsBlock = 128;
  // out[r * ld_out + out_off + c] (+)= in[r * ld_in + in_off + c] for a (rows, cols) block.
  void copy_block(Buffer<float>& out, int out_off, int ld_out, const Buffer<float>& in,
                  int in_off, int ld_in, int rows, int cols, bool accumulate = false);

 private:
  Context& ctx_;
  Kernel fill_, transpose_, sum_rows_, sum_row_blocks_, copy_block_;
  Buffer<float> partial_sums_;  // workspace of sum_rows: (blocks, cols)
};

}  // namespace gesturecl::nn
