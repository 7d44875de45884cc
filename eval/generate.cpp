#include "eval/generate.hpp"
#include "io/text.hpp"

#include <cmath>
#include <filesystem>

#include "data/dataset.hpp"
#include "data/features.hpp"
#include "config/model_skeleton.hpp"
#include "nn/checkpoint.hpp"
#include "data/dataset_cache.hpp"

#include <nlohmann/json.hpp>

namespace gesturecl::eval {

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
  m.config = config::parse_config(info.config, m.path + " (its config)");
  m.normalisation = data::parse_normalisation(info.normalisation, m.path);
  try {
    const nlohmann::json p = nlohmann::json::parse(info.provenance);
    if (p.contains("skeleton") && p["skeleton"].contains("bone_lengths_cm")) {
      const std::vector<double> l = p["skeleton"]["bone_lengths_cm"].get<std::vector<double>>();
      if (l.size() == size_t(config::kModelJoints)) m.bone_lengths = l;
    }
  } catch (const nlohmann::json::exception&) {
    // A provenance that is not what train writes gives no skeleton; generation needs none.
  }
  const config::GeneratorConfig& g = m.config.networks.generator;
  if (m.normalisation.speech_mean.size() != size_t(g.speech_features) ||
      m.normalisation.motion_mean.size() != size_t(3 * g.joints)) {
    throw data::DataError(m.path + ": its normalisation has " + std::to_string(m.normalisation.speech_mean.size()) +
                          " speech and " + std::to_string(m.normalisation.motion_mean.size()) +
                          " motion features, its generator " + std::to_string(g.speech_features) + " and " +
                          std::to_string(3 * g.joints));
  }
  if (g.speech_features != m.config.features.coefficients + 1 || g.joints != config::kModelJoints) {
    throw data::DataError(m.path + ": its generator takes " + std::to_string(g.speech_features) + " features and gives " +
                          std::to_string(g.joints) + " joints; the feature pipeline gives " +
                          std::to_string(m.config.features.coefficients + 1) + " and the model skeleton has " +
                          std::to_string(config::kModelJoints));
  }
  m.generator = std::make_unique<nn::Generator>(ctx, g);
  nn::load_checkpoint(m.path, {m.generator.get()});
  return m;
}

Generated generate_motion(Context& ctx, Model& model, const std::string& speech, const GenerateOptions& o) {
  if (o.fps != 100 && o.fps != 20) throw data::DataError("--fps must be 100 or 20, got " + std::to_string(o.fps));
  const config::FeatureConfig& fc = model.config.features;
  Generated out;
  const data::Audio source = data::read_audio(speech);
  out.speech_seconds = source.seconds();
  if (out.speech_seconds < 1.0) {
    throw data::DataError(speech + ": " + io::number(out.speech_seconds) + " s of audio; generation needs at least 1 s");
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
  if (f.frames < 1) throw data::DataError(speech + ": too short for one 20 fps frame");
  const int T = stream_frames(f.frames), V = model.generator->output_features();
  std::vector<float> y = std::move(generate_streams(ctx, *model.generator, model.normalisation, {&f.values}, model.config.speech_frames)[0]);
  // A value that is not finite is a fault (of the device, the driver or the model's weights),
  // never motion: nothing is written.
  for (size_t i = 0; i < y.size(); ++i) {
    if (!std::isfinite(y[i])) {
      throw std::runtime_error(speech + ": the generator's output at 20 fps frame " + std::to_string(i / size_t(V)) +
                               ", value " + std::to_string(i % size_t(V)) + " is " + std::to_string(y[i]) +
                               ", not a finite number (a fault of the device or driver, or a damaged model, " +
                               model.path + "); nothing written");
    }
  }
  out.fps = o.fps;
  out.positions = o.fps == 20 ? std::move(y) : data::interpolate_stream(y, T, V);
  out.frames = int(out.positions.size() / size_t(V));
  return out;
}

std::vector<std::vector<float>> generate_streams(Context& ctx, nn::Generator& generator,
                                                 const data::Normalisation& z,
                                                 const std::vector<const std::vector<float>*>& features,
                                                 config::SpeechFrames speech) {
  const int S = generator.input_features(), V = generator.output_features(), B = int(features.size());
  const int step = 5;  // 100 fps -> 20 fps (§3.1): offset 0's frames
  int T = 0;
  for (const std::vector<float>* f : features) T = std::max(T, stream_frames(int(f->size() / size_t(S))));
  if (B == 0 || T == 0) return std::vector<std::vector<float>>(size_t(B));
  std::vector<float> x(size_t(T) * B * S, 0.0f);
  for (int b = 0; b < B; ++b) {
    const std::vector<float>& f = *features[size_t(b)];
    const int frames = int(f.size() / size_t(S)), Tb = stream_frames(frames);
    std::vector<float> frame(static_cast<size_t>(S));
    for (int t = 0; t < Tb; ++t) {
      data::speech_frame(f, frames, S, step * t, speech, frame.data());
      for (int j = 0; j < S; ++j) x[(size_t(t) * B + b) * S + j] = z.speech(frame[size_t(j)], j);
    }
  }
  generator.forward(Buffer<float>(ctx, x), T, B, false);
  const std::vector<float> y = generator.output().download();
  std::vector<std::vector<float>> out(static_cast<size_t>(B));
  for (int b = 0; b < B; ++b) {
    const int Tb = stream_frames(int(features[size_t(b)]->size() / size_t(S)));
    out[size_t(b)].resize(size_t(Tb) * V);
    for (int t = 0; t < Tb; ++t)
      for (int v = 0; v < V; ++v) out[size_t(b)][size_t(t) * V + v] = z.motion_value(y[(size_t(t) * B + b) * V + v], v);
  }
  return out;
}

}  // namespace gesturecl::eval
