#include "train/generate.hpp"

#include <cmath>
#include <filesystem>

#include "data/dataset.hpp"
#include "data/features.hpp"
#include "data/model_skeleton.hpp"
#include "nn/formats/checkpoint.hpp"
#include "train/dataset_cache.hpp"

namespace gesturecl::train {

namespace fs = std::filesystem;

Model load_model(Context& ctx, const std::string& path_or_run_dir) {
  Model m;
  m.path = fs::is_directory(path_or_run_dir) ? (fs::path(path_or_run_dir) / "model.safetensors").string()
                                             : path_or_run_dir;
  if (!fs::exists(m.path)) {
    throw data::DataError(m.path + ": no such model" +
                          (fs::is_directory(path_or_run_dir) ? " (has the run finished? gesturecl train writes it last)"
                                                             : ""));
  }
  const nn::CheckpointInfo info = nn::read_checkpoint_info(m.path);
  m.config = parse_config(info.config, m.path + " (its config)");
  m.normalisation = parse_normalisation(info.normalisation, m.path);
  const nn::GeneratorConfig& g = m.config.networks.generator;
  if (m.normalisation.speech_mean.size() != size_t(g.speech_features) ||
      m.normalisation.motion_mean.size() != size_t(3 * g.joints)) {
    throw data::DataError(m.path + ": its normalisation has " + std::to_string(m.normalisation.speech_mean.size()) +
                          " speech and " + std::to_string(m.normalisation.motion_mean.size()) +
                          " motion features, its generator " + std::to_string(g.speech_features) + " and " +
                          std::to_string(3 * g.joints));
  }
  if (g.speech_features != m.config.features.coefficients + 1 || g.joints != data::kModelJoints) {
    throw data::DataError(m.path + ": its generator takes " + std::to_string(g.speech_features) + " features and gives " +
                          std::to_string(g.joints) + " joints; the feature pipeline gives " +
                          std::to_string(m.config.features.coefficients + 1) + " and the model skeleton has " +
                          std::to_string(data::kModelJoints));
  }
  m.generator = std::make_unique<nn::Generator>(ctx, g);
  nn::load_checkpoint(m.path, {m.generator.get()});
  return m;
}

Generated generate_motion(Context& ctx, Model& model, const std::string& speech, const GenerateOptions& o) {
  if (o.fps != 100 && o.fps != 20) throw data::DataError("--fps must be 100 or 20, got " + std::to_string(o.fps));
  const data::FeatureConfig& fc = model.config.features;
  Generated out;
  const data::Audio source = data::read_audio(speech);
  out.speech_seconds = source.seconds();
  if (out.speech_seconds < 1.0) {
    throw data::DataError(speech + ": " + std::to_string(out.speech_seconds) + " s of audio; generation needs at least 1 s");
  }
  float peak = 0;
  for (float v : source.samples) peak = std::max(peak, std::abs(v));
  if (peak < 1e-4f) throw data::DataError(speech + ": silent (its loudest sample is below -80 dB of full scale)");
  const std::string narrow = data::narrowband_problem(speech, source.sample_rate, fc);
  if (!narrow.empty()) {
    if (!o.allow_narrowband) throw data::DataError(narrow + " (--allow-narrowband to use it anyway)");
    out.warnings.push_back(narrow);
  }
  const data::SpeechFeatures f = data::extract_features(data::resample(source, fc.sample_rate), fc, speech);
  const int S = f.mfcc + 1, J = model.generator->output_features();
  const int step = 5;  // 100 fps -> 20 fps (§3.1)
  const int T = f.frames / step, B = o.fps == 100 ? step : 1;
  if (T < 1) throw data::DataError(speech + ": too short for one 20 fps frame");
  std::vector<float> x(size_t(T) * B * S);
  for (int t = 0; t < T; ++t)
    for (int k = 0; k < B; ++k)
      for (int j = 0; j < S; ++j)
        x[(size_t(t) * B + k) * S + j] = model.normalisation.speech(f.at(step * t + k, j), j);
  const Buffer<float> xd(ctx, x);
  model.generator->forward(xd, T, B, false);
  std::vector<float> y = model.generator->output().download();
  out.frames = T * B;
  out.fps = o.fps;
  out.positions.resize(size_t(out.frames) * J);
  // Row (t, k) of the output is 100 fps frame step * t + k, which is t * B + k for B = step.
  for (int r = 0; r < out.frames; ++r)
    for (int j = 0; j < J; ++j) out.positions[size_t(r) * J + j] = model.normalisation.motion_value(y[size_t(r) * J + j], j);
  return out;
}

}  // namespace gesturecl::train
