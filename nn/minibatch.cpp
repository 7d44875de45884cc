#include "nn/minibatch.hpp"

namespace gesturecl::nn {

MinibatchDiscrimination::MinibatchDiscrimination(Context& ctx, const std::string& prefix,
                                                 int in_features, int kernels, int dims)
    : weight(ctx, prefix + ".weight", {in_features, kernels, dims}),
      ctx_(ctx),
      gemm_(ctx),
      ops_(ctx),
      forward_(ctx, {"minibatch.cl"}, "minibatch_forward"),
      backward_(ctx, {"minibatch.cl"}, "minibatch_backward"),
      A_(in_features),
      K_(kernels),
      C_(dims),
      m_(ctx, 1),
      dm_(ctx, 1) {}

void MinibatchDiscrimination::forward(const Buffer<float>& x, int N, Buffer<float>& out) {
  const int KC = K_ * C_, W = A_ + K_;
  N_ = N;
  x_ = &x;
  ensure_size(ctx_, m_, size_t(N) * KC);
  gemm_.run(GemmForm::NN, N, KC, A_, 1.0f, {&x, 0, A_}, {&weight.value, 0, KC}, 0.0f, {&m_, 0, KC});
  ops_.copy_block(out, 0, W, x, 0, A_, N, A_);
  forward_.args(out, A_, W, m_, N, K_, C_).launch(Range(K_, N), Range(std::min(K_, 64), 1));
}

void MinibatchDiscrimination::backward(const Buffer<float>& dout, Buffer<float>* dx,
                                       bool accumulate_dx) {
  if (x_ == nullptr) throw BackendError("MinibatchDiscrimination::backward before forward");
  const int N = N_, KC = K_ * C_, W = A_ + K_;
  ensure_size(ctx_, dm_, size_t(N) * KC);
  backward_.args(dm_, m_, dout, A_, W, N, K_, C_).launch(Range(KC, N), Range(std::min(KC, 64), 1));
  gemm_.run(GemmForm::TN, A_, KC, N, 1.0f, {x_, 0, A_}, {&dm_, 0, KC}, 1.0f, {&weight.grad, 0, KC});
  if (dx == nullptr) return;
  ops_.copy_block(*dx, 0, A_, dout, 0, W, N, A_, accumulate_dx);
  gemm_.run(GemmForm::NT, N, A_, KC, 1.0f, {&dm_, 0, KC}, {&weight.value, 0, KC}, 1.0f,
            {dx, 0, A_});
}

}  // namespace gesturecl::nn
