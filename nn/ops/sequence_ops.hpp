// Helpers over time-major sequences (T, B, F) with their backward passes (kernels/sequence.cl,
// kernels/tensor.cl): per-frame offsets, a subset of columns (joints), time reversal, selection
// of one step, and concatenation along features. Backward passes write their input gradient,
// or add to it when accumulate is true.
#pragma once

#include "nn/ops/tensor_ops.hpp"

namespace gesturecl::nn {

class SequenceOps {
 public:
  explicit SequenceOps(Context& ctx);

  // out[t] = x[t] - x[t-1] (t >= 1), out[0] = 0; BF = B * F.
  void frame_offsets(Buffer<float>& out, const Buffer<float>& x, int T, int BF);
  void frame_offsets_backward(Buffer<float>& dx, const Buffer<float>& dy, int T, int BF,
                              bool accumulate = false);

  // out (R, F_out) = the columns index[0 .. F_out) of x (R, F_in).
  void gather_columns(Buffer<float>& out, const Buffer<float>& x, const Buffer<int>& index, int R,
                      int F_in, int F_out);
  void scatter_columns(Buffer<float>& dx, const Buffer<float>& dy, const Buffer<int>& index, int R,
                       int F_in, int F_out, bool accumulate = false);

  // out[t] = x[T-1-t]; its own backward.
  void reverse_time(Buffer<float>& out, const Buffer<float>& x, int T, int BF);

  // out (B, F) = x[t] of x (T, B, F), and its backward (dx = dy at step t, 0 elsewhere).
  void select_step(Buffer<float>& out, const Buffer<float>& x, int t, int BF);
  void select_step_backward(Buffer<float>& dx, const Buffer<float>& dy, int t, int T, int BF,
                            bool accumulate = false);

  // out (R, F_a + F_b) = [a (R, F_a) | b (R, F_b)], and its backward into da and db.
  void concat(Buffer<float>& out, const Buffer<float>& a, int F_a, const Buffer<float>& b, int F_b,
              int R);
  // out (D1, D0, F) = x (D0, D1, F): (T, B, F) <-> (B, T, F). Its backward is the same call with
  // D0 and D1 exchanged.
  void swap_leading_axes(Buffer<float>& out, const Buffer<float>& x, int D0, int D1, int F);
  void concat_backward(Buffer<float>* da, Buffer<float>* db, const Buffer<float>& dout, int F_a,
                       int F_b, int R, bool accumulate = false);

  // out (R, F) = x (R, F) * scale (F) per column, written or added; its own backward.
  void scale_columns(Buffer<float>& out, const Buffer<float>& x, const Buffer<float>& scale, int R,
                     int F, bool accumulate = false);

 private:
  TensorOps ops_;
  Kernel offsets_, offsets_backward_, gather_, scatter_, reverse_, select_backward_, swap_, scale_;
};

}  // namespace gesturecl::nn
