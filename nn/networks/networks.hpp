// The paper's six networks built from one configuration (config/networks.hpp), in the order
// of the training schedule. The displacement discriminator shares the motion discriminator's
// architecture under its own name.
#pragma once

#include <cstdint>
#include <vector>

#include "nn/networks/generator.hpp"
#include "nn/networks/minibatch_discriminator.hpp"
#include "nn/networks/motion_discriminator.hpp"
#include "nn/networks/phase_classifier.hpp"
#include "nn/networks/phase_discriminator.hpp"

namespace gesturecl::nn {

// The parameters the six networks of `config` hold, from their shapes alone (nothing is
// allocated): what Networks checks against the device before it builds anything.
std::uint64_t planned_parameter_count(const config::NetworksConfig& config);

// Throws BackendError when training the networks of `config` could not fit the device: their
// parameters with a gradient and two optimizer moments each (16 bytes a parameter) must fit
// into half the device's global memory (the other half is left for activations). Said with the
// numbers, before anything is allocated or initialised.
void check_networks_fit(const Context& ctx, const config::NetworksConfig& config);

struct Networks {
  Networks(Context& ctx, const config::NetworksConfig& config)
      : fits((check_networks_fit(ctx, config), true)),
        generator(ctx, config.generator),
        phase_classifier(ctx, config.phase_classifier),
        phase_discriminator(ctx, config.phase_discriminator, config.phase_classifier.classes),
        motion_discriminator(ctx, "motion_discriminator", config.motion_discriminator),
        displacement_discriminator(ctx, "displacement_discriminator",
                                   config.displacement_discriminator),
        minibatch_discriminator(ctx, config.minibatch_discriminator, config.frames) {}

  std::vector<Network*> all() {
    return {&generator, &phase_classifier, &phase_discriminator, &motion_discriminator,
            &displacement_discriminator, &minibatch_discriminator};
  }
  void init(std::uint64_t seed) {
    for (Network* n : all()) n->init(seed);
  }
  // Data-parallel training (nn/replicas.hpp): the layers that see the whole batch — the
  // generator's and the classifier's batch norm, minibatch discrimination — see every
  // replica's share (null: this process's batch alone).
  void set_replicas(Replicas* r) {
    generator.bn.set_replicas(r);
    phase_classifier.bn.set_replicas(r);
    minibatch_discriminator.minibatch.set_replicas(r);
  }

  bool fits;  // first: check_networks_fit runs before any network is built
  Generator generator;
  PhaseClassifier phase_classifier;
  PhaseDiscriminator phase_discriminator;
  MotionDiscriminator motion_discriminator;
  MotionDiscriminator displacement_discriminator;
  MinibatchDiscriminator minibatch_discriminator;
};

}  // namespace gesturecl::nn
