// The phase-structure discriminator (paper §6.1, Figure 6 a): per frame, the phase classifier's
// class probabilities + F0 -> Dense(256, relu) "fc_in" -> dropout 0.5 -> BiLSTM(256 per
// direction) "bilstm" with dropout 0.4 and recurrent dropout 0.3 -> Dense(1) "fc_out" on the
// final states of both directions [h_n forward | h_n reverse] -> one logit per sequence.
// x (T, B, C + 1) -> logits (B).
#pragma once

#include "nn/layers/dense.hpp"
#include "nn/layers/lstm.hpp"
#include "nn/networks/network.hpp"
#include "config/networks.hpp"
#include "nn/ops/sequence_ops.hpp"

namespace gesturecl::nn {

class PhaseDiscriminator : public Discriminator {
 public:
  // classes: the phase classifier's; the input has classes + 1 features (F0 last).
  PhaseDiscriminator(Context& ctx, const config::PhaseDiscriminatorConfig& config, int classes);
  int input_features() const override { return inputs_; }
  void forward(const Buffer<float>& x, int T, int B, bool train, RngKey key = {}) override;
  void backward(const Buffer<float>& dlogits, Buffer<float>* dx,
                bool accumulate_dx = false) override;
  const Buffer<float>& logits() const override { return logits_; }
  std::vector<Param*> params() override;
  void init(std::uint64_t seed) override;

  Dense fc_in;
  DropoutLayer drop;
  BiLstm bilstm;
  Dense fc_out;

 private:
  Context& ctx_;
  SequenceOps seq_;
  config::PhaseDiscriminatorConfig config_;
  int inputs_;
  int T_ = 0, B_ = 0;
  Buffer<float> a1_, out_, final_, logits_;
  Buffer<float> dfinal_, dh_fwd_, dh_rev_, da1d_;
};

}  // namespace gesturecl::nn
