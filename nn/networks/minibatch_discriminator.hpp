// The minibatch discriminator (paper §6.3, eq. 2, Figure 6 b): the 63 joint values of all T
// frames of a sequence, flattened to one row of T*63 -> minibatch discrimination "minibatch"
// (K kernels of C dimensions; the row gets K similarity features appended) -> the input
// transformation Dense(256, relu) "fc_in" -> dropout -> a second feed-forward transformation
// Dense(256, relu) "fc_hidden" -> Dense(1) "fc_out" -> one logit per sequence. Figure 6's
// caption gives the order (minibatch layer, input transformation, dropout, "another
// feed-forward transformation", sigmoid output); the second layer's size and activation are
// not in the paper. It compares the sequences of a batch with each other, so a batch of one
// judges nothing but itself.
// x (T, B, 63), time-major like every sequence, is turned into (B, T*63) on the device.
#pragma once

#include "nn/layers/dense.hpp"
#include "nn/ops/gemm.hpp"
#include "nn/layers/minibatch.hpp"
#include "nn/networks/network.hpp"
#include "config/networks.hpp"
#include "nn/ops/sequence_ops.hpp"

namespace gesturecl::nn {

class MinibatchDiscriminator : public Discriminator {
 public:
  // frames: T, fixed by the flattened input size.
  MinibatchDiscriminator(Context& ctx, const config::MinibatchDiscriminatorConfig& config, int frames);
  int input_features() const override { return config_.features; }
  int frames() const { return frames_; }
  void forward(const Buffer<float>& x, int T, int B, bool train, RngKey key = {}) override;
  void backward(const Buffer<float>& dlogits, Buffer<float>* dx,
                bool accumulate_dx = false) override;
  const Buffer<float>& logits() const override { return logits_; }
  std::vector<Param*> params() override;
  void init(std::uint64_t seed) override;

  MinibatchDiscrimination minibatch;
  Dense fc_in;
  DropoutLayer drop;
  Dense fc_hidden;
  Dense fc_out;

 private:
  Context& ctx_;
  Gemm gemm_;
  SequenceOps seq_;
  TensorOps ops_;
  config::MinibatchDiscriminatorConfig config_;
  int frames_;
  bool per_frame_;  // config input Frames
  int B_ = 0, N_ = 0;  // N_: the samples eq. 2 compares (B, or T * B per frame)
  Buffer<float> rows_, m_, f_, a1_, a2_, pooled_, logits_;  // f_: the similarities alone (raw_input false)
  Buffer<float> da2_, dpooled_, da1d_, df_, dm_, drows_, dx_tmp_;
  Buffer<float> ones_;  // (T): the mean over frames as a product
};

}  // namespace gesturecl::nn
