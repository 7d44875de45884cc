#include "nn/ops/tensor_ops.hpp"

#include <algorithm>

namespace gesturecl::nn {

TensorOps::TensorOps(Context& ctx)
    : ctx_(ctx),
      fill_(ctx, {"tensor.cl"}, "fill_value"),
      transpose_(ctx, {"tensor.cl"}, "transpose"),
      sum_rows_(ctx, {"tensor.cl"}, "sum_rows"),
      sum_row_blocks_(ctx, {"tensor.cl"}, "sum_row_blocks"),
      copy_block_(ctx, {"tensor.cl"}, "copy_block"),
      partial_sums_(ctx, 1) {}

void TensorOps::fill(Buffer<float>& x, int n, float value) {
  fill_.args(x, n, value).launch(n, 64);
}

void TensorOps::transpose(Buffer<float>& out, const Buffer<float>& in, int rows, int cols,
                          int in_off, int ld_in, int out_off) {
  // One work-item per 16 x 16 block; a work-group is 8 blocks across by 4 down, a 64 x 128
  // tile (PoCL runs a work-group as one task): it reads 64 input rows 512 bytes each and writes
  // 128 output rows 256 bytes each, where a column of 4 blocks wrote 1,024 output rows 64 bytes
  // each per sweep across the columns. From memory (transpose_cold/3200x1024) that took
  // 2.9-4.2 ms against 1.6-1.8 for this tile, and 8 x 8 or 16 x 4 blocks no better.
  const std::size_t col_blocks = (static_cast<std::size_t>(cols) + 15) / 16;
  const std::size_t row_blocks = (static_cast<std::size_t>(rows) + 15) / 16;
  transpose_.args(out, out_off, in, in_off, ld_in > 0 ? ld_in : cols, rows, cols)
      .launch(Range(col_blocks, row_blocks),
              Range(std::min<std::size_t>(8, col_blocks), std::min<std::size_t>(4, row_blocks)));
}

void TensorOps::sum_rows(Buffer<float>& out, const Buffer<float>& in, int rows, int cols,
                         float beta, Buffer<float>* out2) {
  // One work-item per 16 columns; work-groups of one item (the vectors are explicit).
  const std::size_t col_groups = (static_cast<std::size_t>(cols) + 15) / 16;
  if (rows >= 2 * kSumRowsBlock) {
    const int blocks = (rows + kSumRowsBlock - 1) / kSumRowsBlock;
    if (partial_sums_.size() < size_t(blocks) * cols) partial_sums_ = Buffer<float>(ctx_, size_t(blocks) * cols);
    sum_row_blocks_.args(partial_sums_, in, rows, cols, kSumRowsBlock)
        .launch(Range((cols + 255) / 256, blocks), Range(1, 1));
    sum_rows_.args(out, out2, partial_sums_, blocks, cols, beta).launch(col_groups, 1);
    return;
  }
  sum_rows_.args(out, out2, in, rows, cols, beta).launch(col_groups, 1);
}

void TensorOps::copy_block(Buffer<float>& out, int out_off, int ld_out, const Buffer<float>& in,
                           int in_off, int ld_in, int rows, int cols, bool accumulate) {
  copy_block_.args(out, out_off, ld_out, in, in_off, ld_in, rows, cols, accumulate ? 1 : 0)
      .launch(Range(cols, rows), Range(16, 4));
}

}  // namespace gesturecl::nn
