// The six networks at tiny sizes, behind one adapter (forward, output, backward), for the
// whole-network tests (tests/networks_test.cpp) and the PyTorch interop test.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "nn/checkpoint.hpp"
#include "nn/networks/networks.hpp"

namespace gesturecl::testing {

// Every size small and distinct (a transposed shape would not fit), the paper's dropout rates.
inline config::NetworksConfig tiny_config(int frames = 6) {
  config::NetworksConfig c;
  c.frames = frames;
  c.generator.speech_features = 5;
  c.generator.dense = 7;
  c.generator.gru = 6;
  c.generator.joints = 3;
  c.phase_classifier.inputs = 5;
  c.phase_classifier.dense = 6;
  c.phase_classifier.lstm = 5;
  c.phase_classifier.bilstm = 4;
  c.phase_classifier.classes = 4;
  c.phase_discriminator.dense = 6;
  c.phase_discriminator.bilstm = 5;
  c.motion_discriminator.inputs = 8;
  c.motion_discriminator.dense = 7;
  c.motion_discriminator.lstm = 6;
  c.displacement_discriminator.inputs = 4;
  c.displacement_discriminator.dense = 5;
  c.displacement_discriminator.lstm = 6;
  c.minibatch_discriminator.features = 3;
  c.minibatch_discriminator.kernels = 4;
  c.minibatch_discriminator.dims = 3;
  c.minibatch_discriminator.dense = 6;
  c.minibatch_discriminator.hidden = 5;
  return c;
}

inline nn::CheckpointInfo checkpoint_info(const std::string& config, const std::string& stage, long step) {
  nn::CheckpointInfo info;
  info.config = config;
  info.stage = stage;
  info.step = step;
  return info;
}

// One network seen as x (T, B, in) -> out (out_count values) with a backward from dout.
struct NetCase {
  std::string name;
  nn::Network* net;
  int in_features;
  size_t out_count;
  std::function<void(const Buffer<float>& x, bool train, nn::RngKey key)> forward;
  std::function<const Buffer<float>&()> output;
  std::function<void(const Buffer<float>& dout, Buffer<float>* dx)> backward;
};

inline std::vector<NetCase> net_cases(nn::Networks& n, int T, int B) {
  std::vector<NetCase> cases;
  auto& g = n.generator;
  cases.push_back({"generator", &g, g.input_features(), size_t(T) * B * g.output_features(),
                   [&g, T, B](const Buffer<float>& x, bool train, nn::RngKey k) { g.forward(x, T, B, train, k); },
                   [&g]() -> const Buffer<float>& { return g.output(); },
                   [&g](const Buffer<float>& d, Buffer<float>* dx) { g.backward(d, dx); }});
  auto& c = n.phase_classifier;
  cases.push_back({"phase_classifier", &c, c.input_features(), size_t(T) * B * c.classes(),
                   [&c, T, B](const Buffer<float>& x, bool train, nn::RngKey k) { c.forward(x, T, B, train, k); },
                   [&c]() -> const Buffer<float>& { return c.probabilities(); },
                   [&c](const Buffer<float>& d, Buffer<float>* dx) { c.backward_probabilities(d, dx); }});
  for (nn::Discriminator* d : std::vector<nn::Discriminator*>{
           &n.phase_discriminator, &n.motion_discriminator, &n.displacement_discriminator,
           &n.minibatch_discriminator}) {
    cases.push_back({d->name(), d, d->input_features(), size_t(B),
                     [d, T, B](const Buffer<float>& x, bool train, nn::RngKey k) { d->forward(x, T, B, train, k); },
                     [d]() -> const Buffer<float>& { return d->logits(); },
                     [d](const Buffer<float>& dl, Buffer<float>* dx) { d->backward(dl, dx); }});
  }
  return cases;
}

}  // namespace gesturecl::testing
