#include "nn/networks/minibatch_discriminator.hpp"

#include "nn/layers/init.hpp"

namespace gesturecl::nn {

namespace {
constexpr std::uint32_t kRngBase = 600;  // sites: 0 drop
}

MinibatchDiscriminator::MinibatchDiscriminator(Context& ctx, const config::MinibatchDiscriminatorConfig& c,
                                               int frames)
    : Discriminator("minibatch_discriminator", kRngBase),
      minibatch(ctx, "minibatch_discriminator.minibatch", config::minibatch_sample_values(c, frames), c.kernels, c.dims),
      fc_in(ctx, "minibatch_discriminator.fc_in", (c.raw_input ? config::minibatch_sample_values(c, frames) : 0) + c.kernels,
            c.dense, Activation::Relu),
      drop(ctx),
      fc_hidden(ctx, "minibatch_discriminator.fc_hidden", c.dense, c.hidden, Activation::Relu),
      fc_out(ctx, "minibatch_discriminator.fc_out", c.hidden, 1, Activation::Linear),
      ctx_(ctx),
      gemm_(ctx),
      seq_(ctx),
      ops_(ctx),
      config_(c),
      frames_(frames),
      per_frame_(c.input == config::MinibatchDiscriminatorConfig::Input::Frames),
      rows_(ctx, 1), m_(ctx, 1), f_(ctx, 1), a1_(ctx, 1), a2_(ctx, 1), pooled_(ctx, 1), logits_(ctx, 1),
      da2_(ctx, 1), dpooled_(ctx, 1), da1d_(ctx, 1), df_(ctx, 1), dm_(ctx, 1), drows_(ctx, 1), dx_tmp_(ctx, 1),
      ones_(ctx, std::vector<float>(size_t(std::max(frames, 1)), 1.0f)) {
  drop.p = c.dropout;
}

void MinibatchDiscriminator::forward(const Buffer<float>& x, int T, int B, bool train, RngKey key) {
  if (T != frames_) {
    throw BackendError("minibatch_discriminator: built for T = " + std::to_string(frames_) +
                       " frames, given " + std::to_string(T));
  }
  B_ = B;
  N_ = per_frame_ ? T * B : B;
  const int N = N_, A = minibatch.in_features(), W = minibatch.out_features(), D = config_.dense,
            H = config_.hidden, K = config_.kernels;
  ensure_size(ctx_, m_, size_t(N) * W);
  ensure_size(ctx_, a1_, size_t(N) * D);
  ensure_size(ctx_, a2_, size_t(N) * H);
  ensure_size(ctx_, logits_, size_t(B));
  // Samples: the (T, B, 63) frames as they are, or each sequence flattened to (B, T*63).
  const Buffer<float>* rows = &x;
  if (!per_frame_) {
    ensure_size(ctx_, rows_, size_t(B) * A);
    seq_.swap_leading_axes(rows_, x, T, B, config_.features);
    rows = &rows_;
  }
  // Per frame, eq. 2 compares the B frames of one time step (time-major rows: T groups of B).
  minibatch.forward(*rows, N, m_, per_frame_ ? T : 1);
  if (config_.raw_input) {
    fc_in.forward(m_, N, a1_);
  } else {
    ensure_size(ctx_, f_, size_t(N) * K);
    ops_.copy_block(f_, 0, K, m_, A, W, N, K);  // the similarities alone
    fc_in.forward(f_, N, a1_);
  }
  const Buffer<float>& a1d = drop.forward(a1_, N * D, train, site_key(key, 0));
  fc_hidden.forward(a1d, N, a2_);
  if (!per_frame_) {
    fc_out.forward(a2_, B, logits_);
    return;
  }
  // The frames' features averaged over time: pooled (1, B*H) = (1/T) ones (1, T) a2 (T, B*H).
  ensure_size(ctx_, pooled_, size_t(B) * H);
  gemm_.run(GemmForm::NN, 1, B * H, T, 1.0f / float(T), {&ones_, 0, T}, {&a2_, 0, B * H}, 0.0f, {&pooled_, 0, B * H});
  fc_out.forward(pooled_, B, logits_);
}

void MinibatchDiscriminator::backward(const Buffer<float>& dlogits, Buffer<float>* dx,
                                      bool accumulate_dx) {
  const int N = N_, A = minibatch.in_features(), W = minibatch.out_features(), D = config_.dense,
            H = config_.hidden, K = config_.kernels, T = frames_;
  ensure_size(ctx_, da2_, size_t(N) * H);
  ensure_size(ctx_, da1d_, size_t(N) * D);
  ensure_size(ctx_, dm_, size_t(N) * W);
  if (per_frame_) {
    ensure_size(ctx_, dpooled_, size_t(B_) * H);
    fc_out.backward(dlogits, &dpooled_);
    // da2 (T, B*H) = (1/T) ones (T, 1) dpooled (1, B*H).
    gemm_.run(GemmForm::NN, T, B_ * H, 1, 1.0f / float(T), {&ones_, 0, 1}, {&dpooled_, 0, B_ * H}, 0.0f,
              {&da2_, 0, B_ * H});
  } else {
    fc_out.backward(dlogits, &da2_);
  }
  fc_hidden.backward(da2_, &da1d_);
  if (config_.raw_input) {
    fc_in.backward(drop.backward(da1d_), &dm_);
  } else {
    ensure_size(ctx_, df_, size_t(N) * K);
    fc_in.backward(drop.backward(da1d_), &df_);
    ops_.fill(dm_, N * W, 0.0f);
    ops_.copy_block(dm_, A, W, df_, 0, K, N, K);
  }
  if (dx == nullptr) {
    minibatch.backward(dm_, nullptr);
    return;
  }
  if (per_frame_) {
    minibatch.backward(dm_, dx, accumulate_dx);  // the samples are the (T, B, 63) frames
    return;
  }
  ensure_size(ctx_, drows_, size_t(B_) * A);
  minibatch.backward(dm_, &drows_);
  // Back to time-major; added through a temporary when accumulating.
  if (!accumulate_dx) {
    seq_.swap_leading_axes(*dx, drows_, B_, frames_, config_.features);
    return;
  }
  ensure_size(ctx_, dx_tmp_, size_t(B_) * A);
  seq_.swap_leading_axes(dx_tmp_, drows_, B_, frames_, config_.features);
  ops_.copy_block(*dx, 0, B_ * A, dx_tmp_, 0, B_ * A, 1, B_ * A, true);
}

std::vector<Param*> MinibatchDiscriminator::params() {
  std::vector<Param*> all;
  append(all, minibatch.params());
  append(all, fc_in.params());
  append(all, fc_hidden.params());
  append(all, fc_out.params());
  return all;
}

void MinibatchDiscriminator::init(std::uint64_t seed) {
  init_layer(minibatch, seed);
  init_layer(fc_in, seed);
  init_layer(fc_hidden, seed);
  init_layer(fc_out, seed);
}

}  // namespace gesturecl::nn
