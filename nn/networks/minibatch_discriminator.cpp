#include "nn/networks/minibatch_discriminator.hpp"

#include "nn/layers/init.hpp"

namespace gesturecl::nn {

namespace {
constexpr std::uint32_t kRngBase = 600;  // sites: 0 drop
}

MinibatchDiscriminator::MinibatchDiscriminator(Context& ctx, const MinibatchDiscriminatorConfig& c,
                                               int frames)
    : Discriminator("minibatch_discriminator", kRngBase),
      minibatch(ctx, "minibatch_discriminator.minibatch", frames * c.features, c.kernels, c.dims),
      fc_in(ctx, "minibatch_discriminator.fc_in", frames * c.features + c.kernels, c.dense,
            Activation::Relu),
      drop(ctx),
      fc_hidden(ctx, "minibatch_discriminator.fc_hidden", c.dense, c.hidden, Activation::Relu),
      fc_out(ctx, "minibatch_discriminator.fc_out", c.hidden, 1, Activation::Linear),
      ctx_(ctx),
      seq_(ctx),
      ops_(ctx),
      config_(c),
      frames_(frames),
      rows_(ctx, 1), m_(ctx, 1), a1_(ctx, 1), a2_(ctx, 1), logits_(ctx, 1),
      da2_(ctx, 1), da1d_(ctx, 1), dm_(ctx, 1), drows_(ctx, 1), dx_tmp_(ctx, 1) {
  drop.p = c.dropout;
}

void MinibatchDiscriminator::forward(const Buffer<float>& x, int T, int B, bool train, RngKey key) {
  if (T != frames_) {
    throw BackendError("minibatch_discriminator: built for T = " + std::to_string(frames_) +
                       " frames, given " + std::to_string(T));
  }
  B_ = B;
  const int A = minibatch.in_features(), W = minibatch.out_features(), D = config_.dense,
            H = config_.hidden;
  ensure_size(ctx_, rows_, size_t(B) * A);
  ensure_size(ctx_, m_, size_t(B) * W);
  ensure_size(ctx_, a1_, size_t(B) * D);
  ensure_size(ctx_, a2_, size_t(B) * H);
  ensure_size(ctx_, logits_, size_t(B));
  seq_.swap_leading_axes(rows_, x, T, B, config_.features);
  minibatch.forward(rows_, B, m_);
  fc_in.forward(m_, B, a1_);
  const Buffer<float>& a1d = drop.forward(a1_, B * D, train, site_key(key, 0));
  fc_hidden.forward(a1d, B, a2_);
  fc_out.forward(a2_, B, logits_);
}

void MinibatchDiscriminator::backward(const Buffer<float>& dlogits, Buffer<float>* dx,
                                      bool accumulate_dx) {
  const int A = minibatch.in_features(), W = minibatch.out_features(), D = config_.dense,
            H = config_.hidden;
  ensure_size(ctx_, da2_, size_t(B_) * H);
  ensure_size(ctx_, da1d_, size_t(B_) * D);
  ensure_size(ctx_, dm_, size_t(B_) * W);
  fc_out.backward(dlogits, &da2_);
  fc_hidden.backward(da2_, &da1d_);
  fc_in.backward(drop.backward(da1d_), &dm_);
  if (dx == nullptr) {
    minibatch.backward(dm_, nullptr);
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
