// The gesture generator (paper §5.1, Figure 5): per frame, 27 speech features (26 MFCC + F0)
// -> Dense(256, relu) "fc_in" -> dropout -> BatchNorm "bn" -> GRU(256) "gru" (with input
// dropout) -> Dense(63, linear) "fc_out": x, y, z of the 21 joints. Sequences are time-major:
// x (T, B, 27) -> y (T, B, 63). The dropout rates switch between MSE pretraining and adversarial
// training (set_stage).
#pragma once

#include "nn/layers/batchnorm.hpp"
#include "nn/layers/dense.hpp"
#include "nn/layers/gru.hpp"
#include "nn/ops/tensor_ops.hpp"
#include "nn/networks/network.hpp"
#include "config/networks.hpp"

namespace gesturecl::nn {

class Generator : public Network {
 public:
  Generator(Context& ctx, const config::GeneratorConfig& config);
  const config::GeneratorConfig& config() const { return config_; }
  int input_features() const { return config_.speech_features; }
  int output_features() const { return 3 * config_.joints; }

  // The dropout rates of MSE pretraining (adversarial = false) or of adversarial training.
  void set_stage(bool adversarial);

  // x (T, B, 27) -> output() (T, B, 63). With warmup P > 0, x is (P + T, B, 27): P frames of
  // the speech before the window, over which the GRU runs first, so that the window starts from
  // the state the speech before it leaves (as in generation over a whole recording) instead of
  // a zero state; output() is the last T frames, and the warm-up frames get no gradient.
  // h0 (B, 256): the GRU's state before the first frame (null: zeros), as generate --stream
  // carries it from one piece of speech to the next.
  void forward(const Buffer<float>& x, int T, int B, bool train, RngKey key = {}, int warmup = 0,
               const Buffer<float>* h0 = nullptr);
  // The GRU's state after the last frame of the last forward (B, 256) into h: what the next
  // piece's forward takes as h0.
  void final_state(Buffer<float>& h);
  // dy (T, B, 63) -> parameter gradients +=; dx (T, B, 27) written (or added) when not null.
  void backward(const Buffer<float>& dy, Buffer<float>* dx, bool accumulate_dx = false);
  const Buffer<float>& output() const { return y_; }

  std::vector<Param*> params() override;
  std::vector<StateTensor> state() override;
  void init(std::uint64_t seed) override;

  Dense fc_in;
  DropoutLayer drop;
  BatchNorm bn;
  Gru gru;
  Dense fc_out;

 private:
  Context& ctx_;
  config::GeneratorConfig config_;
  TensorOps ops_;
  int T_ = 0, B_ = 0, P_ = 0;  // P_: warm-up frames
  Buffer<float> a1_, a2_, h_, y_;  // ((P+T)*B, 256) fc_in out, bn out; (P+T, B, 256) gru out; (T*B, 63)
  Buffer<float> y_all_, dy_all_;   // with warm-up: ((P+T)*B, 63) fc_out over every frame, its gradient
  Buffer<float> dh_, da2_, da1d_;
};

}  // namespace gesturecl::nn
