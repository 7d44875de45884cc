// Generation with a trained model (`gesturecl generate`): a run's model.safetensors (the
// generator, the frozen classifier, the normalisation and the config in its metadata) on any
// speech recording.
//
// The speech goes through the training pipeline exactly (data/features.hpp with the model's
// [features], the model's normalisation). The generator was trained on 20 fps windows taken at
// five offsets of the 100 fps features (§3.1); here each offset k (frames k, k+5, ...) is one
// sequence of the batch and the GRU runs over the whole recording in one pass, from a zero
// state, so there are no seams at window boundaries at all (carrying state across windows
// would give the same result with more bookkeeping). At 100 fps the five outputs are
// interleaved back (frame 5t + k is offset k's frame t); at 20 fps offset 0 alone is run. The
// last N mod 5 frames of the 100 fps features are dropped. Output: joint positions in cm, the
// model's 21 joints (data/model_skeleton.hpp), de-normalised.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "data/audio.hpp"
#include "data/windows.hpp"
#include "nn/networks/generator.hpp"
#include "train/config.hpp"

namespace gesturecl::train {

struct Model {
  std::string path;
  Config config;
  data::Normalisation normalisation;
  std::unique_ptr<nn::Generator> generator;
};

// MODEL.safetensors, or a run folder holding model.safetensors. Throws naming the file when it
// is not a model: no generator, no normalisation, or sizes that disagree with its config.
Model load_model(Context& ctx, const std::string& path_or_run_dir);

struct GenerateOptions {
  int fps = 100;                  // 100 or 20
  bool allow_narrowband = false;  // audio recorded below 2 x [features] mel_high
};

struct Generated {
  std::vector<float> positions;   // (frames, 21, 3) in cm
  int frames = 0;
  double fps = 0;
  double speech_seconds = 0;
  std::vector<std::string> warnings;
};

// Throws naming `speech` on unreadable, too short (< 1 s), silent or (unless allowed)
// narrow-band audio.
Generated generate_motion(Context& ctx, Model& model, const std::string& speech, const GenerateOptions& options);

}  // namespace gesturecl::train
