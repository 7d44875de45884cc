#include "nn/networks/discriminator_inputs.hpp"

#include "nn/layers/param.hpp"

namespace gesturecl::nn {

DiscriminatorInputs::DiscriminatorInputs(Context& ctx, const std::vector<int>& arm_columns,
                                         int joint_values, int speech_features, bool classifier_pitch)
    : ctx_(ctx),
      seq_(ctx),
      arm_(ctx, arm_columns),
      f0_index_(ctx, std::vector<int>{speech_features - 1}),
      A_(static_cast<int>(arm_columns.size())),
      J_(joint_values),
      S_(speech_features),
      pitch_(classifier_pitch),
      arm_values_(ctx, 1), offsets_(ctx, 1), f0_(ctx, 1), d_offsets_(ctx, 1), d_arm_(ctx, 1) {}

void DiscriminatorInputs::f0(const Buffer<float>& s, int R) {
  ensure_size(ctx_, f0_, size_t(R));
  seq_.gather_columns(f0_, s, f0_index_, R, S_, 1);
}

void DiscriminatorInputs::motion(Buffer<float>& out, const Buffer<float>& y, const Buffer<float>& s,
                                 int T, int B) {
  seq_.concat(out, y, J_, s, S_, T * B);
}

void DiscriminatorInputs::motion_backward(Buffer<float>& dy, const Buffer<float>& dout, int T, int B) {
  seq_.concat_backward(&dy, nullptr, dout, J_, S_, T * B, true);
}

void DiscriminatorInputs::displacement(Buffer<float>& out, const Buffer<float>& y, int T, int B) {
  const int R = T * B;
  ensure_size(ctx_, arm_values_, size_t(R) * A_);
  seq_.gather_columns(arm_values_, y, arm_, R, J_, A_);
  seq_.frame_offsets(out, arm_values_, T, B * A_);
}

void DiscriminatorInputs::displacement_backward(Buffer<float>& dy, const Buffer<float>& dout, int T,
                                                int B) {
  const int R = T * B;
  ensure_size(ctx_, d_arm_, size_t(R) * A_);
  seq_.frame_offsets_backward(d_arm_, dout, T, B * A_);
  seq_.scatter_columns(dy, d_arm_, arm_, R, J_, A_, true);
}

void DiscriminatorInputs::classifier(Buffer<float>& out, const Buffer<float>& y,
                                     const Buffer<float>& s, int T, int B) {
  if (!pitch_) {
    displacement(out, y, T, B);
    return;
  }
  const int R = T * B;
  ensure_size(ctx_, offsets_, size_t(R) * A_);
  displacement(offsets_, y, T, B);
  f0(s, R);
  seq_.concat(out, offsets_, A_, f0_, 1, R);
}

void DiscriminatorInputs::classifier_backward(Buffer<float>& dy, const Buffer<float>& dout, int T,
                                              int B) {
  if (!pitch_) {
    displacement_backward(dy, dout, T, B);
    return;
  }
  const int R = T * B;
  ensure_size(ctx_, d_offsets_, size_t(R) * A_);
  seq_.concat_backward(&d_offsets_, nullptr, dout, A_, 1, R);
  displacement_backward(dy, d_offsets_, T, B);
}

void DiscriminatorInputs::phase(Buffer<float>& out, const Buffer<float>& p, int C,
                                const Buffer<float>& s, int T, int B) {
  f0(s, T * B);
  seq_.concat(out, p, C, f0_, 1, T * B);
}

void DiscriminatorInputs::phase_backward(Buffer<float>& dp, const Buffer<float>& dout, int C, int T,
                                         int B) {
  seq_.concat_backward(&dp, nullptr, dout, C, 1, T * B);
}

}  // namespace gesturecl::nn
