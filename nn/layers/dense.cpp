#include "nn/layers/dense.hpp"

namespace gesturecl::nn {

Dense::Dense(Context& ctx, const std::string& prefix, int in_features, int out_features,
             Activation activation)
    : weight(ctx, prefix + ".weight", {out_features, in_features}),
      bias(ctx, prefix + ".bias", {out_features}),
      ctx_(ctx),
      gemm_(ctx),
      ops_(ctx),
      act_forward_(ctx, {"dense.cl"}, "activation_forward"),
      act_backward_(ctx, {"dense.cl"}, "activation_backward"),
      I_(in_features),
      O_(out_features),
      activation_(activation),
      d_pre_(ctx, 1) {}

void Dense::forward(const Buffer<float>& x, int N, Buffer<float>& y) {
  N_ = N;
  x_ = &x;
  y_ = &y;
  // y = x W^T: an NT product (nn/ops/gemm.hpp picks dot products for a batch of rows, as the
  // discriminators' dense layers on B sequences, and transpose + NN for T*B rows).
  gemm_.run(GemmForm::NT, N, O_, I_, 1.0f, {&x, 0, I_}, {&weight.value, 0, I_}, 0.0f, {&y, 0, O_}, &bias.value);
  if (activation_ != Activation::Linear) {
    act_forward_.args(y, N * O_, static_cast<int>(activation_)).launch(N * O_, 64);
  }
}

void Dense::backward(const Buffer<float>& dy, Buffer<float>* dx, bool accumulate_dx) {
  if (x_ == nullptr) throw BackendError("Dense::backward before forward");
  const Buffer<float>* d_pre = &dy;
  if (activation_ != Activation::Linear) {
    ensure_size(ctx_, d_pre_, size_t(N_) * O_);
    act_backward_.args(d_pre_, dy, *y_, N_ * O_, static_cast<int>(activation_)).launch(N_ * O_, 64);
    d_pre = &d_pre_;
  }
  if (!weight.frozen) {
    gemm_.run(GemmForm::TN, O_, I_, N_, 1.0f, {d_pre, 0, O_}, {x_, 0, I_}, 1.0f, {&weight.grad, 0, I_});
  }
  if (!bias.frozen) ops_.sum_rows(bias.grad, *d_pre, N_, O_, 1.0f);
  if (dx) {
    gemm_.run(GemmForm::NN, N_, I_, O_, 1.0f, {d_pre, 0, O_}, {&weight.value, 0, I_},
              accumulate_dx ? 1.0f : 0.0f, {dx, 0, I_});
  }
}

}  // namespace gesturecl::nn
