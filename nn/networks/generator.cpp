#include "nn/networks/generator.hpp"

#include "nn/layers/init.hpp"

namespace gesturecl::nn {

namespace {
constexpr std::uint32_t kRngBase = 100;  // dropout sites: 0 fc_in, 1-2 gru
}

Generator::Generator(Context& ctx, const config::GeneratorConfig& c)
    : Network("generator", kRngBase),
      fc_in(ctx, "generator.fc_in", c.speech_features, c.dense, Activation::Relu),
      drop(ctx),
      bn(ctx, "generator.bn", c.dense),
      gru(ctx, "generator.gru", c.dense, c.gru),
      fc_out(ctx, "generator.fc_out", c.gru, 3 * c.joints, Activation::Linear),
      ctx_(ctx),
      config_(c),
      ops_(ctx),
      a1_(ctx, 1), a2_(ctx, 1), h_(ctx, 1), y_(ctx, 1), y_all_(ctx, 1), dy_all_(ctx, 1),
      dh_(ctx, 1), da2_(ctx, 1), da1d_(ctx, 1) {
  set_stage(false);
}

void Generator::set_stage(bool adversarial) {
  drop.p = adversarial ? config_.dropout_adversarial : config_.dropout_pretrain;
  gru.dropout = {adversarial ? config_.gru_dropout_adversarial : config_.gru_dropout_pretrain,
                 config_.gru_recurrent_dropout};
}

void Generator::forward(const Buffer<float>& x, int T, int B, bool train, RngKey key, int warmup,
                        const Buffer<float>* h0) {
  T_ = T;
  B_ = B;
  P_ = warmup;
  const int S = P_ + T, N = S * B, D = config_.dense, J = output_features();
  ensure_size(ctx_, a1_, size_t(N) * D);
  ensure_size(ctx_, a2_, size_t(N) * D);
  ensure_size(ctx_, h_, size_t(N) * config_.gru);
  ensure_size(ctx_, y_, size_t(T) * B * J);
  // Inference computes every frame the same way however many frames run together (a fixed
  // product path for the dense layers; the GRU's input projection is row-invariant on both of
  // its paths): generation over a whole recording and generate --stream over its pieces give
  // the same bits. Training keeps the fastest path for its shape.
  const Gemm::NtPath path = train ? Gemm::NtPath::Auto : Gemm::NtPath::Transpose;
  fc_in.set_nt_path(path);
  fc_out.set_nt_path(path);
  fc_in.forward(x, N, a1_);
  const Buffer<float>& a1d = drop.forward(a1_, N * D, train, site_key(key, 0));
  bn.forward(a1d, N, a2_, train);
  gru.forward(a2_, S, B, {&h_, config_.gru, 0}, h0, train, site_key(key, 1));
  if (P_ == 0) {
    fc_out.forward(h_, N, y_);
    return;
  }
  ensure_size(ctx_, y_all_, size_t(N) * J);
  fc_out.forward(h_, N, y_all_);
  ops_.copy_block(y_, 0, T * B * J, y_all_, P_ * B * J, N * J, 1, T * B * J);  // the window's frames
}

void Generator::final_state(Buffer<float>& h) {
  const int BH = B_ * config_.gru;
  ensure_size(ctx_, h, size_t(BH));
  ops_.copy_block(h, 0, BH, h_, (P_ + T_ - 1) * BH, BH, 1, BH);
}

void Generator::backward(const Buffer<float>& dy, Buffer<float>* dx, bool accumulate_dx) {
  const int N = (P_ + T_) * B_, D = config_.dense, J = output_features();
  ensure_size(ctx_, dh_, size_t(N) * config_.gru);
  ensure_size(ctx_, da2_, size_t(N) * D);
  ensure_size(ctx_, da1d_, size_t(N) * D);
  if (P_ == 0) {
    fc_out.backward(dy, &dh_);
  } else {
    ensure_size(ctx_, dy_all_, size_t(N) * J);
    ops_.fill(dy_all_, P_ * B_ * J, 0.0f);
    ops_.copy_block(dy_all_, P_ * B_ * J, N * J, dy, 0, T_ * B_ * J, 1, T_ * B_ * J);
    fc_out.backward(dy_all_, &dh_);
  }
  gru.backward({&dh_, config_.gru, 0}, nullptr, &da2_, false);  // over all P + T frames
  bn.backward(da2_, &da1d_);
  fc_in.backward(drop.backward(da1d_), dx, accumulate_dx);
}

std::vector<Param*> Generator::params() {
  std::vector<Param*> all;
  append(all, fc_in.params());
  append(all, bn.params());
  append(all, gru.params());
  append(all, fc_out.params());
  return all;
}

std::vector<StateTensor> Generator::state() {
  return bn.state();
}

void Generator::init(std::uint64_t seed) {
  init_layer(fc_in, seed);
  init_layer(bn);
  init_layer(gru, seed);
  init_layer(fc_out, seed);
}

}  // namespace gesturecl::nn
