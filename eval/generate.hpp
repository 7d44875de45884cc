// Generation with a trained model (`gesturecl generate`): a run's model.safetensors (the
// generator, the frozen classifier, the normalisation and the config in its metadata) on any
// speech recording.
//
// The speech goes through the training pipeline exactly (data/features.hpp with the model's
// [features], the model's normalisation). The generator was trained on 20 fps windows taken at
// five offsets of the 100 fps features (§3.1); the offsets are training augmentation, and a
// recording gets one motion: offset 0's 20 fps frames (100 fps frames 0, 5, 10, ...) as one
// sequence, the GRU over the whole recording in one pass from a zero state (no windows, so no
// seams), de-normalised. That stream is the 20 fps output; the 100 fps output is the same
// stream interpolated (data::interpolate_stream: frame 5t is stream frame t exactly), so both
// rates describe one motion. 20 fps frames: ceil(N / 5) of N feature frames; 100 fps frames:
// 5 (ceil(N / 5) - 1) + 1 <= N (the last few 10 ms after the last 20 fps frame are not
// extrapolated). Output: joint positions in cm, the model's 21 joints
// (config/model_skeleton.hpp).
//
// `gesturecl eval` and the training-time validation call generate_streams, the same path
// without the audio file, on held-out takes.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "data/audio.hpp"
#include "data/windows.hpp"
#include "nn/networks/generator.hpp"
#include "config/config.hpp"

namespace gesturecl::eval {

struct Model {
  std::string path;
  config::Config config;
  data::Normalisation normalisation;
  std::unique_ptr<nn::Generator> generator;
  // The training skeleton's bone lengths (cm, per model joint; provenance `skeleton`), empty for
  // a model that does not record them.
  std::vector<double> bone_lengths;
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

// The 20 fps frames of generation for a recording of `frames` 100 fps feature frames.
inline int stream_frames(int frames) { return (frames + 4) / 5; }

// The generation path on speech features already extracted: per sequence, its raw 100 fps
// features (frames, 27: 26 MFCC, F0 in Hz) -> the generator's 20 fps stream (stream_frames,
// 63) in cm, in inference mode from a zero state. Several sequences run as one batch, padded at
// their ends (the GRU is causal and inference normalises per frame, so each sequence's frames
// are those it gets alone); generate_motion runs one.
std::vector<std::vector<float>> generate_streams(Context& ctx, nn::Generator& generator,
                                                 const data::Normalisation& normalisation,
                                                 const std::vector<const std::vector<float>*>& features,
                                                 config::SpeechFrames speech);

}  // namespace gesturecl::eval
