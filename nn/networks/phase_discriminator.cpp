#include "nn/networks/phase_discriminator.hpp"

#include "nn/layers/init.hpp"

namespace gesturecl::nn {

namespace {
constexpr std::uint32_t kRngBase = 300;  // sites: 0 drop, 1-4 bilstm (input, recurrent) x 2
}

PhaseDiscriminator::PhaseDiscriminator(Context& ctx, const config::PhaseDiscriminatorConfig& c,
                                       int classes)
    : Discriminator("phase_discriminator", kRngBase),
      fc_in(ctx, "phase_discriminator.fc_in", classes + 1, c.dense, Activation::Relu),
      drop(ctx),
      bilstm(ctx, "phase_discriminator.bilstm", c.dense, c.bilstm),
      fc_out(ctx, "phase_discriminator.fc_out", 2 * c.bilstm, 1, Activation::Linear),
      ctx_(ctx),
      seq_(ctx),
      config_(c),
      inputs_(classes + 1),
      a1_(ctx, 1), out_(ctx, 1), final_(ctx, 1), logits_(ctx, 1),
      dfinal_(ctx, 1), dh_fwd_(ctx, 1), dh_rev_(ctx, 1), da1d_(ctx, 1) {
  drop.p = c.dropout;
  bilstm.set_dropout({c.rnn_dropout, c.rnn_recurrent_dropout});
}

void PhaseDiscriminator::forward(const Buffer<float>& x, int T, int B, bool train, RngKey key) {
  T_ = T;
  B_ = B;
  const int N = T * B, D = config_.dense, H = config_.bilstm;
  ensure_size(ctx_, a1_, size_t(N) * D);
  ensure_size(ctx_, out_, size_t(N) * 2 * H);
  ensure_size(ctx_, final_, size_t(B) * 2 * H);
  ensure_size(ctx_, logits_, size_t(B));
  fc_in.forward(x, N, a1_);
  const Buffer<float>& a1d = drop.forward(a1_, N * D, train, site_key(key, 0));
  bilstm.forward(a1d, T, B, out_, train, site_key(key, 1));
  seq_.concat(final_, bilstm.forward_direction().h_n(), H, bilstm.reverse_direction().h_n(), H, B);
  fc_out.forward(final_, B, logits_);
}

void PhaseDiscriminator::backward(const Buffer<float>& dlogits, Buffer<float>* dx,
                                  bool accumulate_dx) {
  const int N = T_ * B_, D = config_.dense, H = config_.bilstm;
  ensure_size(ctx_, dfinal_, size_t(B_) * 2 * H);
  ensure_size(ctx_, dh_fwd_, size_t(B_) * H);
  ensure_size(ctx_, dh_rev_, size_t(B_) * H);
  ensure_size(ctx_, da1d_, size_t(N) * D);
  fc_out.backward(dlogits, &dfinal_);
  seq_.concat_backward(&dh_fwd_, &dh_rev_, dfinal_, H, H, B_);
  bilstm.backward(nullptr, &dh_fwd_, &dh_rev_, &da1d_);
  fc_in.backward(drop.backward(da1d_), dx, accumulate_dx);
}

std::vector<Param*> PhaseDiscriminator::params() {
  std::vector<Param*> all;
  append(all, fc_in.params());
  append(all, bilstm.params());
  append(all, fc_out.params());
  return all;
}

void PhaseDiscriminator::init(std::uint64_t seed) {
  init_layer(fc_in, seed);
  init_layer(bilstm, seed);
  init_layer(fc_out, seed);
}

}  // namespace gesturecl::nn
