// The inputs of the discriminators and of the phase classifier, built on the device from the
// generator's motion y (T, B, 63) (or real motion) and the speech features s (T, B, 27, F0 last),
// with the backward passes that carry the generator's adversarial gradient back to y:
//   motion realism:  [y | s]                                  (T, B, 63 + 27)
//   displacement:    offsets of the arm columns of y           (T, B, 48)
//   phase classifier:[offsets of the arm columns of y | F0]    (T, B, 48 + 1), or the offsets
//                    alone (T, B, 48) for a classifier without pitch (Table 3)
//   phase structure: [classifier probabilities p | F0]         (T, B, C + 1)
// Offsets are per frame (frame t minus frame t - 1, the first frame 0). Backward passes add
// into dy (several discriminators share one gradient buffer); F0 and the speech features get no
// gradient.
#pragma once

#include "nn/ops/sequence_ops.hpp"

namespace gesturecl::nn {

class DiscriminatorInputs {
 public:
  // arm_columns: the 48 columns of the 16 arm and hand joints (config/model_skeleton.hpp);
  // joint_values: the generator's outputs (63); speech_features: 27, F0 the last;
  // classifier_pitch: whether the phase classifier's input ends with F0
  // ([phase_classifier] pitch).
  DiscriminatorInputs(Context& ctx, const std::vector<int>& arm_columns, int joint_values,
                      int speech_features, bool classifier_pitch = true);
  int arm_values() const { return A_; }
  int classifier_features() const { return A_ + (pitch_ ? 1 : 0); }

  void motion(Buffer<float>& out, const Buffer<float>& y, const Buffer<float>& s, int T, int B);
  void motion_backward(Buffer<float>& dy, const Buffer<float>& dout, int T, int B);

  void displacement(Buffer<float>& out, const Buffer<float>& y, int T, int B);
  void displacement_backward(Buffer<float>& dy, const Buffer<float>& dout, int T, int B);

  void classifier(Buffer<float>& out, const Buffer<float>& y, const Buffer<float>& s, int T, int B);
  void classifier_backward(Buffer<float>& dy, const Buffer<float>& dout, int T, int B);

  // p (T, B, C) -> (T, B, C + 1); its backward writes dp (T, B, C).
  void phase(Buffer<float>& out, const Buffer<float>& p, int C, const Buffer<float>& s, int T, int B);
  void phase_backward(Buffer<float>& dp, const Buffer<float>& dout, int C, int T, int B);

 private:
  void f0(const Buffer<float>& s, int R);  // f0_ (R, 1) = the last speech feature
  Context& ctx_;
  SequenceOps seq_;
  Buffer<int> arm_, f0_index_;
  int A_, J_, S_;
  bool pitch_;
  Buffer<float> arm_values_, offsets_, f0_, d_offsets_, d_arm_;
};

}  // namespace gesturecl::nn
