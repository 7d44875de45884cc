// What the six networks of the paper share (nn/networks/generator.hpp, nn/networks/phase_classifier.hpp,
// nn/networks/phase_discriminator.hpp, nn/networks/motion_discriminator.hpp, nn/networks/minibatch_discriminator.hpp): a
// name that prefixes every tensor ("generator.gru.weight_ih_l0"), the trainable parameters,
// the non-trained state a checkpoint also keeps (batch-norm running statistics), and Keras'
// initialisation from a seed (nn/layers/init.hpp).
//
// Modes: forward(..., train = true) draws dropout masks from the RngKey and normalises with the
// batch statistics (updating the running ones); train = false turns every dropout off and
// normalises with the running statistics. backward() follows the mode of the last forward, so a
// frozen network (the phase classifier in adversarial training, in inference mode) still passes
// gradients to its input. Parameter gradients accumulate (nn/layers/param.hpp).
//
// RNG: a network adds its own dropout-site ids to key.tensor, from a base that no other network
// uses, so that two networks given the same key never share a mask.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "nn/layers/dropout.hpp"
#include "nn/layers/param.hpp"

namespace gesturecl::nn {

class Network {
 public:
  virtual ~Network() = default;
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;

  const std::string& name() const { return name_; }
  virtual std::vector<Param*> params() = 0;
  virtual std::vector<StateTensor> state() { return {}; }
  // Keras' default initialisation of every parameter and state tensor, from seed.
  virtual void init(std::uint64_t seed) = 0;
  std::size_t parameter_count();

 protected:
  Network(std::string name, std::uint32_t rng_base) : name_(std::move(name)), rng_base_(rng_base) {}
  // The key of dropout site `site` of this network.
  RngKey site_key(RngKey key, std::uint32_t site) const {
    return {key.seed, key.step, key.tensor + rng_base_ + site};
  }

 private:
  std::string name_;
  std::uint32_t rng_base_;
};

// A discriminator judges whole sequences: x (T, B, F) -> one logit per sequence (the sigmoid is
// fused into the BCE loss, nn/layers/loss.hpp).
class Discriminator : public Network {
 public:
  virtual int input_features() const = 0;
  virtual void forward(const Buffer<float>& x, int T, int B, bool train, RngKey key = {}) = 0;
  // dlogits (B) -> parameter gradients +=; dx (T, B, F) written (or added to) when not null.
  virtual void backward(const Buffer<float>& dlogits, Buffer<float>* dx,
                        bool accumulate_dx = false) = 0;
  // (B) logits of the last forward.
  virtual const Buffer<float>& logits() const = 0;

 protected:
  using Network::Network;
};

}  // namespace gesturecl::nn
