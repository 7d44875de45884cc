#include "nn/networks/motion_discriminator.hpp"

#include "nn/layers/init.hpp"

namespace gesturecl::nn {

namespace {
// sites: 0 drop, 1-2 lstm (input, recurrent); the displacement discriminator uses the next base
std::uint32_t rng_base(const std::string& name) {
  return name == "displacement_discriminator" ? 500 : 400;
}
}  // namespace

MotionDiscriminator::MotionDiscriminator(Context& ctx, const std::string& name,
                                         const config::MotionDiscriminatorConfig& c)
    : Discriminator(name, rng_base(name)),
      fc_in(ctx, name + ".fc_in", c.inputs, c.dense, Activation::Relu),
      drop(ctx),
      lstm(ctx, name + ".lstm", c.dense, c.lstm),
      fc_out(ctx, name + ".fc_out", c.lstm, 1, Activation::Linear),
      ctx_(ctx),
      config_(c),
      a1_(ctx, 1), h_(ctx, 1), logits_(ctx, 1), dh_n_(ctx, 1), da1d_(ctx, 1) {
  drop.p = c.dropout;
  lstm.dropout = {c.rnn_dropout, c.rnn_recurrent_dropout};
}

void MotionDiscriminator::forward(const Buffer<float>& x, int T, int B, bool train, RngKey key) {
  T_ = T;
  B_ = B;
  const int N = T * B, D = config_.dense, H = config_.lstm;
  ensure_size(ctx_, a1_, size_t(N) * D);
  ensure_size(ctx_, h_, size_t(N) * H);
  ensure_size(ctx_, logits_, size_t(B));
  fc_in.forward(x, N, a1_);
  const Buffer<float>& a1d = drop.forward(a1_, N * D, train, site_key(key, 0));
  lstm.forward(a1d, T, B, {&h_, H, 0}, nullptr, nullptr, train, site_key(key, 1));
  fc_out.forward(lstm.h_n(), B, logits_);
}

void MotionDiscriminator::backward(const Buffer<float>& dlogits, Buffer<float>* dx,
                                   bool accumulate_dx) {
  const int N = T_ * B_, D = config_.dense, H = config_.lstm;
  ensure_size(ctx_, dh_n_, size_t(B_) * H);
  ensure_size(ctx_, da1d_, size_t(N) * D);
  fc_out.backward(dlogits, &dh_n_);
  lstm.backward({nullptr, H, 0}, &dh_n_, nullptr, &da1d_, false);
  fc_in.backward(drop.backward(da1d_), dx, accumulate_dx);
}

std::vector<Param*> MotionDiscriminator::params() {
  std::vector<Param*> all;
  append(all, fc_in.params());
  append(all, lstm.params());
  append(all, fc_out.params());
  return all;
}

void MotionDiscriminator::init(std::uint64_t seed) {
  init_layer(fc_in, seed);
  init_layer(lstm, seed);
  init_layer(fc_out, seed);
}

}  // namespace gesturecl::nn
