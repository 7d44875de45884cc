// `gesturecl synth`: a synthetic speech-gesture corpus in the formats of a real dataset, per
// take NAME.wav (espeak-ng speech, data/synth/synth_speech.hpp), NAME.bvh (120 fps, the procedural
// gesture model, data/synth/synth_motion.hpp) and NAME.tsv (the true phases, the nine labels of
// Table 1), so that `gesturecl prepare DIR --joint-map synthetic` reads it like any dataset.
// The same seed and length give the same files. Every file is written atomically.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace gesturecl::data {

struct SynthOptions {
  double minutes = 10;
  std::uint64_t seed = 1;
  double take_seconds = 60;  // the last take holds the remainder (at least 5 s)
};

struct SynthSummary {
  int takes = 0;
  double seconds = 0;
  int strokes = 0;
};

SynthSummary synthesize_corpus(const std::string& dir, const SynthOptions& options,
                               const std::function<void(const std::string&)>& progress);

}  // namespace gesturecl::data
