#include "nn/networks/phase_classifier.hpp"

#include "nn/layers/init.hpp"

namespace gesturecl::nn {

namespace {
constexpr std::uint32_t kRngBase = 200;  // sites: 0 drop_in, 1 drop_lstm, 2 drop_bilstm
}

PhaseClassifier::PhaseClassifier(Context& ctx, const config::PhaseClassifierConfig& c)
    : Network("phase_classifier", kRngBase),
      fc_in(ctx, "phase_classifier.fc_in", c.inputs, c.dense, Activation::Linear),
      drop_in(ctx), drop_lstm(ctx), drop_bilstm(ctx),
      lstm(ctx, "phase_classifier.lstm", c.dense, c.lstm),
      bilstm(ctx, "phase_classifier.bilstm", c.lstm, c.bilstm),
      bn(ctx, "phase_classifier.bn", 2 * c.bilstm),
      fc_out(ctx, "phase_classifier.fc_out", 2 * c.bilstm, c.classes, Activation::Linear),
      softmax(ctx),
      ctx_(ctx),
      config_(c),
      a1_(ctx, 1), h1_(ctx, 1), h2_(ctx, 1), a3_(ctx, 1), logits_(ctx, 1), prob_(ctx, 1),
      dlogits_(ctx, 1), da3_(ctx, 1), dh2d_(ctx, 1), dh1d_(ctx, 1), da1d_(ctx, 1) {
  drop_in.p = drop_lstm.p = drop_bilstm.p = c.dropout;
}

void PhaseClassifier::forward(const Buffer<float>& x, int T, int B, bool train, RngKey key) {
  T_ = T;
  B_ = B;
  const int N = T * B, D = config_.dense, H1 = config_.lstm, H2 = 2 * config_.bilstm;
  ensure_size(ctx_, a1_, size_t(N) * D);
  ensure_size(ctx_, h1_, size_t(N) * H1);
  ensure_size(ctx_, h2_, size_t(N) * H2);
  ensure_size(ctx_, a3_, size_t(N) * H2);
  ensure_size(ctx_, logits_, size_t(N) * config_.classes);
  ensure_size(ctx_, prob_, size_t(N) * config_.classes);
  fc_in.forward(x, N, a1_);
  const Buffer<float>& a1d = drop_in.forward(a1_, N * D, train, site_key(key, 0));
  lstm.forward(a1d, T, B, {&h1_, H1, 0}, nullptr, nullptr, train);
  const Buffer<float>& h1d = drop_lstm.forward(h1_, N * H1, train, site_key(key, 1));
  bilstm.forward(h1d, T, B, h2_, train);
  const Buffer<float>& h2d = drop_bilstm.forward(h2_, N * H2, train, site_key(key, 2));
  bn.forward(h2d, N, a3_, train);
  fc_out.forward(a3_, N, logits_);
  softmax.forward(logits_, N, config_.classes, prob_);
}

void PhaseClassifier::backward_logits(const Buffer<float>& dlogits, Buffer<float>* dx,
                                      bool accumulate_dx) {
  const int N = T_ * B_, D = config_.dense, H1 = config_.lstm, H2 = 2 * config_.bilstm;
  ensure_size(ctx_, da3_, size_t(N) * H2);
  ensure_size(ctx_, dh2d_, size_t(N) * H2);
  ensure_size(ctx_, dh1d_, size_t(N) * H1);
  ensure_size(ctx_, da1d_, size_t(N) * D);
  fc_out.backward(dlogits, &da3_);
  bn.backward(da3_, &dh2d_);
  bilstm.backward(&drop_bilstm.backward(dh2d_), nullptr, nullptr, &dh1d_);
  lstm.backward({&drop_lstm.backward(dh1d_), H1, 0}, nullptr, nullptr, &da1d_, false);
  fc_in.backward(drop_in.backward(da1d_), dx, accumulate_dx);
}

void PhaseClassifier::backward_probabilities(const Buffer<float>& dprob, Buffer<float>* dx,
                                             bool accumulate_dx) {
  ensure_size(ctx_, dlogits_, size_t(T_) * B_ * config_.classes);
  softmax.backward(dprob, dlogits_);
  backward_logits(dlogits_, dx, accumulate_dx);
}

std::vector<Param*> PhaseClassifier::params() {
  std::vector<Param*> all;
  append(all, fc_in.params());
  append(all, lstm.params());
  append(all, bilstm.params());
  append(all, bn.params());
  append(all, fc_out.params());
  return all;
}

std::vector<StateTensor> PhaseClassifier::state() {
  return bn.state();
}

void PhaseClassifier::init(std::uint64_t seed) {
  init_layer(fc_in, seed);
  init_layer(lstm, seed);
  init_layer(bilstm, seed);
  init_layer(bn);
  init_layer(fc_out, seed);
}

}  // namespace gesturecl::nn
