#include "nn/ops/sequence_ops.hpp"

namespace gesturecl::nn {

SequenceOps::SequenceOps(Context& ctx)
    : ops_(ctx),
      offsets_(ctx, {"sequence.cl"}, "frame_offsets_forward"),
      offsets_backward_(ctx, {"sequence.cl"}, "frame_offsets_backward"),
      gather_(ctx, {"sequence.cl"}, "gather_columns"),
      scatter_(ctx, {"sequence.cl"}, "scatter_columns"),
      reverse_(ctx, {"sequence.cl"}, "reverse_time"),
      select_backward_(ctx, {"sequence.cl"}, "select_step_backward"),
      swap_(ctx, {"sequence.cl"}, "swap_leading_axes"),
      scale_(ctx, {"sequence.cl"}, "scale_columns") {}

void SequenceOps::scale_columns(Buffer<float>& out, const Buffer<float>& x, const Buffer<float>& scale,
                                int R, int F, bool accumulate) {
  scale_.args(out, x, scale, R, F, accumulate ? 1 : 0).launch(Range(F, R), Range(std::min(F, 64), 1));
}

void SequenceOps::swap_leading_axes(Buffer<float>& out, const Buffer<float>& x, int D0, int D1,
                                    int F) {
  swap_.args(out, x, D0, D1, F).launch(Range(F, D1, D0), Range(std::min(F, 64), 1, 1));
}

void SequenceOps::frame_offsets(Buffer<float>& out, const Buffer<float>& x, int T, int BF) {
  offsets_.args(out, x, T, BF).launch(T * BF, 64);
}

void SequenceOps::frame_offsets_backward(Buffer<float>& dx, const Buffer<float>& dy, int T, int BF,
                                         bool accumulate) {
  offsets_backward_.args(dx, dy, T, BF, accumulate ? 1 : 0).launch(T * BF, 64);
}

void SequenceOps::gather_columns(Buffer<float>& out, const Buffer<float>& x,
                                 const Buffer<int>& index, int R, int F_in, int F_out) {
  gather_.args(out, x, index, R, F_in, F_out).launch(Range(F_out, R), Range(std::min(F_out, 64), 1));
}

void SequenceOps::scatter_columns(Buffer<float>& dx, const Buffer<float>& dy,
                                  const Buffer<int>& index, int R, int F_in, int F_out,
                                  bool accumulate) {
  scatter_.args(dx, dy, index, R, F_in, F_out, accumulate ? 1 : 0)
      .launch(Range(F_in, R), Range(std::min(F_in, 64), 1));
}

void SequenceOps::reverse_time(Buffer<float>& out, const Buffer<float>& x, int T, int BF) {
  reverse_.args(out, x, T, BF).launch(Range(BF, T), Range(std::min(BF, 64), 1));
}

void SequenceOps::select_step(Buffer<float>& out, const Buffer<float>& x, int t, int BF) {
  ops_.copy_block(out, 0, BF, x, t * BF, BF, 1, BF);
}

void SequenceOps::select_step_backward(Buffer<float>& dx, const Buffer<float>& dy, int t, int T,
                                       int BF, bool accumulate) {
  select_backward_.args(dx, dy, t, T, BF, accumulate ? 1 : 0)
      .launch(Range(BF, T), Range(std::min(BF, 64), 1));
}

void SequenceOps::concat(Buffer<float>& out, const Buffer<float>& a, int F_a,
                         const Buffer<float>& b, int F_b, int R) {
  ops_.copy_block(out, 0, F_a + F_b, a, 0, F_a, R, F_a);
  ops_.copy_block(out, F_a, F_a + F_b, b, 0, F_b, R, F_b);
}

void SequenceOps::concat_backward(Buffer<float>* da, Buffer<float>* db, const Buffer<float>& dout,
                                  int F_a, int F_b, int R, bool accumulate) {
  if (da) ops_.copy_block(*da, 0, F_a, dout, 0, F_a + F_b, R, F_a, accumulate);
  if (db) ops_.copy_block(*db, 0, F_b, dout, F_a, F_a + F_b, R, F_b, accumulate);
}

}  // namespace gesturecl::nn
