// The motion-realism discriminator (paper §6.2, Figure 6 a) and the displacement discriminator
// (§6.4), which shares its architecture: per frame, F inputs -> Dense(256, relu) "fc_in" ->
// dropout 0.5 -> LSTM(256) "lstm" with dropout 0.4 and recurrent dropout 0.1 -> Dense(1)
// "fc_out" on the final hidden state -> one logit per sequence. Motion realism: F = 63 joint
// values + 27 speech features, named "motion_discriminator"; displacement: F = 48 per-frame
// offsets of the 16 arm and hand joints, named "displacement_discriminator".
// x (T, B, F) -> logits (B).
#pragma once

#include "nn/layers/dense.hpp"
#include "nn/layers/lstm.hpp"
#include "nn/networks/network.hpp"
#include "config/networks.hpp"

namespace gesturecl::nn {

class MotionDiscriminator : public Discriminator {
 public:
  // name: "motion_discriminator" or "displacement_discriminator" (the tensor prefix).
  MotionDiscriminator(Context& ctx, const std::string& name, const config::MotionDiscriminatorConfig& config);
  int input_features() const override { return config_.inputs; }
  void forward(const Buffer<float>& x, int T, int B, bool train, RngKey key = {}) override;
  void backward(const Buffer<float>& dlogits, Buffer<float>* dx,
                bool accumulate_dx = false) override;
  const Buffer<float>& logits() const override { return logits_; }
  std::vector<Param*> params() override;
  void init(std::uint64_t seed) override;

  Dense fc_in;
  DropoutLayer drop;
  Lstm lstm;
  Dense fc_out;

 private:
  Context& ctx_;
  config::MotionDiscriminatorConfig config_;
  int T_ = 0, B_ = 0;
  Buffer<float> a1_, h_, logits_;
  Buffer<float> dh_n_, da1d_;
};

}  // namespace gesturecl::nn
