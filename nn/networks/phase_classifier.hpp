// The gesture-phase classifier (paper §4.2, Figure 4): per frame, 49 inputs (the x, y, z offsets
// of the 16 arm and hand joints + F0) -> Dense(128, linear) "fc_in" -> dropout -> LSTM(128)
// "lstm" -> dropout -> BiLSTM(128 per direction) "bilstm" -> dropout -> BatchNorm "bn" ->
// Dense(classes) "fc_out" -> softmax per frame (4 or 6 classes). x (T, B, 49) -> logits and
// probabilities (T, B, C). Training uses the fused softmax cross-entropy on the logits
// (nn/layers/loss.hpp, backward_logits); the phase discriminator sees the probabilities, and the
// generator's gradient comes back through them (backward_probabilities).
#pragma once

#include "nn/layers/batchnorm.hpp"
#include "nn/layers/dense.hpp"
#include "nn/layers/lstm.hpp"
#include "nn/networks/network.hpp"
#include "config/networks.hpp"
#include "nn/layers/softmax.hpp"

namespace gesturecl::nn {

class PhaseClassifier : public Network {
 public:
  PhaseClassifier(Context& ctx, const config::PhaseClassifierConfig& config);
  const config::PhaseClassifierConfig& config() const { return config_; }
  int input_features() const { return config_.inputs; }
  int classes() const { return config_.classes; }

  // x (T, B, 49) -> logits(), probabilities() (T, B, C).
  void forward(const Buffer<float>& x, int T, int B, bool train, RngKey key = {});
  // dlogits (T, B, C) -> parameter gradients +=; dx (T, B, 49) written (or added) when not null.
  void backward_logits(const Buffer<float>& dlogits, Buffer<float>* dx, bool accumulate_dx = false);
  // dprobabilities (T, B, C): through the softmax, then as backward_logits.
  void backward_probabilities(const Buffer<float>& dprob, Buffer<float>* dx,
                              bool accumulate_dx = false);
  const Buffer<float>& logits() const { return logits_; }
  const Buffer<float>& probabilities() const { return prob_; }

  std::vector<Param*> params() override;
  std::vector<StateTensor> state() override;
  void init(std::uint64_t seed) override;

  Dense fc_in;
  DropoutLayer drop_in, drop_lstm, drop_bilstm;
  Lstm lstm;
  BiLstm bilstm;
  BatchNorm bn;
  Dense fc_out;
  Softmax softmax;

 private:
  Context& ctx_;
  config::PhaseClassifierConfig config_;
  int T_ = 0, B_ = 0;
  Buffer<float> a1_, h1_, h2_, a3_, logits_, prob_;
  Buffer<float> dlogits_, da3_, dh2d_, dh1d_, da1d_;
};

}  // namespace gesturecl::nn
