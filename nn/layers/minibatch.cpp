#include "nn/layers/minibatch.hpp"

namespace gesturecl::nn {

MinibatchDiscrimination::MinibatchDiscrimination(Context& ctx, const std::string& prefix,
                                                 int in_features, int kernels, int dims)
    : weight(ctx, prefix + ".weight", {in_features, kernels, dims}),
      ctx_(ctx),
      gemm_(ctx),
      ops_(ctx),
      forward_(ctx, {"rnn.cl", "minibatch.cl"}, "minibatch_forward"),
      backward_(ctx, {"rnn.cl", "minibatch.cl"}, "minibatch_backward"),
      forward_pairs_(ctx, {"rnn.cl", "minibatch.cl"}, "minibatch_forward_pairs"),
      backward_pairs_(ctx, {"rnn.cl", "minibatch.cl"}, "minibatch_backward_pairs"),
      A_(in_features),
      K_(kernels),
      C_(dims),
      m_(ctx, 1),
      dm_(ctx, 1),
      dm_t_(ctx, 1),
      dx_t_(ctx, 1),
      dx_tmp_(ctx, 1),
      m_all_(ctx, 1),
      g_(ctx, 1),
      g_all_(ctx, 1) {}

void MinibatchDiscrimination::forward(const Buffer<float>& x, int N, Buffer<float>& out, int groups) {
  const int KC = K_ * C_, W = A_ + K_;
  if (groups < 1 || N % groups != 0) {
    throw BackendError("minibatch discrimination: " + std::to_string(N) + " samples do not make " +
                       std::to_string(groups) + " equal groups");
  }
  N_ = N;
  G_ = groups;
  const int S = N / groups;
  x_ = &x;
  ensure_size(ctx_, m_, size_t(N) * KC);
  gemm_.run(GemmForm::NN, N, KC, A_, 1.0f, {&x, 0, A_}, {&weight.value, 0, KC}, 0.0f, {&m_, 0, KC});
  ops_.copy_block(out, 0, W, x, 0, A_, N, A_);
  if (distributed(replicas_)) {
    const int P = replicas_->count();
    ensure_size(ctx_, m_all_, size_t(P) * N * KC);
    replicas_->gather(m_, size_t(N) * KC, m_all_);
    forward_.args(out, A_, W, m_all_, S, G_, P, K_, C_, replicas_->index() * N, N)
        .launch(Range(K_, N), Range(std::min(K_, 64), 1));
    return;
  }
  if (use_pairs(S)) {
    // A work-item per 16 kernels and group, in work-groups of one: one group of samples (the
    // flattened window's whole batch) is ceil(K / 16) work-items for the cores to share.
    forward_pairs_.args(out, A_, W, m_, S, G_, K_, C_).launch(Range((K_ + 15) / 16, G_), Range(1, 1));
    return;
  }
  forward_.args(out, A_, W, m_, S, G_, 1, K_, C_, 0, N).launch(Range(K_, N), Range(std::min(K_, 64), 1));
}

void MinibatchDiscrimination::backward(const Buffer<float>& dout, Buffer<float>* dx,
                                       bool accumulate_dx) {
  if (x_ == nullptr) throw BackendError("MinibatchDiscrimination::backward before forward");
  const int N = N_, KC = K_ * C_, W = A_ + K_, S = N / G_;
  ensure_size(ctx_, dm_, size_t(N) * KC);
  if (distributed(replicas_)) {
    // Every replica's g = dL/do: the backward of a row sums over all the rows it was compared with.
    const int P = replicas_->count();
    ensure_size(ctx_, g_, size_t(N) * K_);
    ensure_size(ctx_, g_all_, size_t(P) * N * K_);
    ops_.copy_block(g_, 0, K_, dout, A_, W, N, K_);
    replicas_->gather(g_, size_t(N) * K_, g_all_);
    backward_.args(dm_, m_all_, g_all_, 0, K_, S, G_, P, K_, C_, replicas_->index() * N, N)
        .launch(Range(K_, N), Range(std::min(K_, 64), 1));
  } else if (use_pairs(S)) {
    backward_pairs_.args(dm_, m_, dout, A_, W, S, G_, K_, C_).launch(Range((K_ + 15) / 16, G_), Range(1, 1));
  } else {
    backward_.args(dm_, m_, dout, A_, W, S, G_, 1, K_, C_, 0, N).launch(Range(K_, N), Range(std::min(K_, 64), 1));
  }
  if (!weight.frozen) {
    gemm_.run(GemmForm::TN, A_, KC, N, 1.0f, {x_, 0, A_}, {&dm_, 0, KC}, 1.0f, {&weight.grad, 0, KC});
  }
  if (dx == nullptr) return;
  // dx (N, A) (+)= dout's x columns + dm W^T. The product is computed as its transpose,
  // W dm^T (A, N), an NN product that reads W once as stored; as an NT product W (38 MB at the
  // paper's sizes) was transposed first, then read again.
  ensure_size(ctx_, dm_t_, size_t(KC) * N);
  ensure_size(ctx_, dx_t_, size_t(A_) * N);
  ops_.transpose(dm_t_, dm_, N, KC);
  gemm_.run(GemmForm::NN, A_, N, KC, 1.0f, {&weight.value, 0, KC}, {&dm_t_, 0, N}, 0.0f, {&dx_t_, 0, N});
  Buffer<float>* target = dx;
  if (accumulate_dx) {
    ensure_size(ctx_, dx_tmp_, size_t(N) * A_);
    target = &dx_tmp_;
  }
  ops_.transpose(*target, dx_t_, A_, N);
  ops_.copy_block(*target, 0, A_, dout, 0, W, N, A_, true);
  if (accumulate_dx) ops_.copy_block(*dx, 0, A_, dx_tmp_, 0, A_, N, A_, true);
}

}  // namespace gesturecl::nn
