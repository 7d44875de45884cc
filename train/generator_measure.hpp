// What a run measures its generator by at every log step of the stages that train it
// (pretrain, adversarial), so a run can be judged while it trains. `gesturecl train` passes
// eval's held-out measure (eval/held_out.hpp: the validation segments through the generation
// path of `generate`, the same measures `gesturecl eval` reports); the schedule only calls it, so
// train/ needs nothing of eval/. The run logs measure()'s JSON as the line's "validation" and
// line()'s text on the progress line. A measure must leave the generator's state and the random
// streams alone, so a resumed run keeps its bits.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "backend/context.hpp"
#include "nn/networks/generator.hpp"

namespace gesturecl::train {

class GeneratorMeasure {
 public:
  virtual ~GeneratorMeasure() = default;
  virtual nlohmann::json measure(Context& ctx, nn::Generator& generator) const = 0;
  // The progress-line part of a measure, e.g. "val wrist 24.1/23.0 cm/s ..." (generated/real).
  virtual std::string line(const nlohmann::json& measured) const = 0;
};

}  // namespace gesturecl::train
