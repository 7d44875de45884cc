#include "config/config.hpp"

#include "io/atomic_file.hpp"
#include "io/error.hpp"
#include "io/resources.hpp"
#include "io/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <toml++/toml.h>
#include <vector>

namespace gesturecl::config {

namespace {

std::string where(const std::string& source, const toml::source_region& r) {
  return source + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column);
}

// One table's keys: each binds a name to a field with its check. (Keys are copied into a map,
// so the setters take the Keys they run for instead of capturing `this`.)
// The caps of the sizes that shape the networks and their activations.
constexpr int kMaxWidth = 4096, kMaxFrames = 10000, kMaxBatch = 4096;
constexpr int kMaxSpeechWindow = 101;  // 1 s of 100 fps speech frames

class Keys {
 public:
  Keys(const std::string& source, const std::string& table) : source_(source), table_(table) {}

  Keys& positive(const char* key, int& field) {
    setters_[key] = [key, &field](const Keys& self, const toml::node& v) {
      const auto i = v.value_exact<std::int64_t>();
      if (!i) self.fail(v, std::string(key) + " must be an integer");
      if (*i <= 0 || *i > 1000000) self.fail(v, std::string(key) + " must be in [1, 1000000], got " + std::to_string(*i));
      field = static_cast<int>(*i);
    };
    return *this;
  }
  // A layer's width (units, kernels, dims) or another size that sets the networks' shapes:
  // at most `cap` (4096 for widths, 16x the paper's largest), so that no config asks for
  // tensors the machine cannot hold before anything is allocated.
  Keys& size(const char* key, int& field, int cap = kMaxWidth) {
    setters_[key] = [key, &field, cap](const Keys& self, const toml::node& v) {
      const auto i = v.value_exact<std::int64_t>();
      if (!i) self.fail(v, std::string(key) + " must be an integer");
      if (*i <= 0 || *i > cap) {
        self.fail(v, std::string(key) + " must be in [1, " + std::to_string(cap) + "], got " + std::to_string(*i));
      }
      field = static_cast<int>(*i);
    };
    return *this;
  }
  Keys& probability(const char* key, float& field) {
    setters_[key] = [key, &field](const Keys& self, const toml::node& v) {
      const auto d = v.value<double>();  // an integer 0 is accepted too
      if (!d || !(v.is_floating_point() || v.is_integer())) self.fail(v, std::string(key) + " must be a number");
      if (!(*d >= 0.0 && *d < 1.0)) self.fail(v, std::string(key) + " must be a drop probability in [0, 1), got " + std::to_string(*d));
      field = static_cast<float>(*d);
    };
    return *this;
  }
  Keys& number(const char* key, float& field, double lo, double hi) {
    setters_[key] = [key, &field, lo, hi](const Keys& self, const toml::node& v) {
      const auto d = v.value<double>();
      if (!d || !(v.is_floating_point() || v.is_integer())) self.fail(v, std::string(key) + " must be a number");
      if (!(*d >= lo && *d <= hi)) {
        self.fail(v, std::string(key) + " must be in [" + io::number(lo) + ", " + io::number(hi) + "], got " +
                         io::number(*d));
      }
      field = static_cast<float>(*d);
    };
    return *this;
  }
  // A string key that names one of an enum's values.
  template <class E>
  Keys& choice(const char* key, E& field, std::vector<std::pair<std::string, E>> allowed) {
    setters_[key] = [key, &field, allowed](const Keys& self, const toml::node& v) {
      const auto text = v.value_exact<std::string>();
      if (!text) self.fail(v, std::string(key) + " must be a string");
      std::string list;
      for (const auto& [name, value] : allowed) {
        if (*text == name) { field = value; return; }
        list += (list.empty() ? "" : ", ") + name;
      }
      self.fail(v, std::string(key) + " must be one of " + list + ", got '" + io::shortened(*text) + "'");
    };
    return *this;
  }
  Keys& choice(const char* key, std::string& field, std::vector<std::string> allowed) {
    setters_[key] = [key, &field, allowed](const Keys& self, const toml::node& v) {
      const auto text = v.value_exact<std::string>();
      if (!text) self.fail(v, std::string(key) + " must be a string");
      std::string list;
      for (const std::string& a : allowed) {
        if (*text == a) { field = *text; return; }
        list += (list.empty() ? "" : ", ") + a;
      }
      self.fail(v, std::string(key) + " must be one of " + list + ", got '" + io::shortened(*text) + "'");
    };
    return *this;
  }
  Keys& text(const char* key, std::string& field) {
    setters_[key] = [key, &field](const Keys& self, const toml::node& v) {
      const auto t = v.value_exact<std::string>();
      if (!t) self.fail(v, std::string(key) + " must be a string");
      field = *t;
    };
    return *this;
  }
  Keys& nonnegative(const char* key, int& field) {
    setters_[key] = [key, &field](const Keys& self, const toml::node& v) {
      const auto i = v.value_exact<std::int64_t>();
      if (!i || *i < 0 || *i > 1000000) self.fail(v, std::string(key) + " must be an integer in [0, 1000000]");
      field = static_cast<int>(*i);
    };
    return *this;
  }
  // A list of model joint names -> their indices.
  Keys& joint_list(const char* key, std::vector<int>& field) {
    setters_[key] = [key, &field](const Keys& self, const toml::node& v) {
      const toml::array* a = v.as_array();
      if (!a || a->empty()) self.fail(v, std::string(key) + " must be a list of model joint names");
      field.clear();
      for (const toml::node& e : *a) field.push_back(self.joint(e, key));
    };
    return *this;
  }
  // A list of [tip, wrist] name pairs -> flattened indices.
  Keys& joint_pairs(const char* key, std::vector<int>& field) {
    setters_[key] = [key, &field](const Keys& self, const toml::node& v) {
      const toml::array* a = v.as_array();
      if (!a) self.fail(v, std::string(key) + " must be a list of [fingertip, wrist] pairs");
      field.clear();
      for (const toml::node& e : *a) {
        const toml::array* pair = e.as_array();
        if (!pair || pair->size() != 2) self.fail(e, std::string(key) + ": each entry must be [fingertip, wrist]");
        field.push_back(self.joint(*pair->get(0), key));
        field.push_back(self.joint(*pair->get(1), key));
      }
    };
    return *this;
  }
  Keys& boolean(const char* key, bool& field) {
    setters_[key] = [key, &field](const Keys& self, const toml::node& v) {
      const auto b = v.value_exact<bool>();
      if (!b) self.fail(v, std::string(key) + " must be true or false");
      field = *b;
    };
    return *this;
  }
  Keys& seed(const char* key, std::uint64_t& field) {
    setters_[key] = [key, &field](const Keys& self, const toml::node& v) {
      const auto i = v.value_exact<std::int64_t>();
      if (!i || *i < 0) self.fail(v, std::string(key) + " must be a non-negative integer");
      field = static_cast<std::uint64_t>(*i);
    };
    return *this;
  }

  void apply(const toml::table& t) const {
    for (auto&& [k, v] : t) {
      auto it = setters_.find(std::string(k.str()));
      if (it == setters_.end()) {
        throw ConfigError(where(source_, k.source()) + ": unknown key '" + io::shortened(std::string(k.str())) +
                          "' in [" + table_ + "]");
      }
      it->second(*this, v);
    }
  }

 private:
  int joint(const toml::node& e, const char* key) const {
    const auto name = e.value_exact<std::string>();
    if (!name) fail(e, std::string(key) + ": joints are given by name (strings)");
    const int j = config::model_joint(*name);
    if (j < 0) fail(e, std::string(key) + ": '" + io::shortened(*name) + "' is not one of the 21 model joints");
    return j;
  }
  [[noreturn]] void fail(const toml::node& v, const std::string& what) const {
    throw ConfigError(where(source_, v.source()) + ": [" + table_ + "] " + what);
  }
  std::string source_, table_;
  std::map<std::string, std::function<void(const Keys&, const toml::node&)>> setters_;
};

Keys motion_keys(const std::string& source, const std::string& table, config::MotionDiscriminatorConfig& m) {
  Keys k(source, table);
  k.size("inputs", m.inputs).size("dense", m.dense).size("lstm", m.lstm)
      .probability("dropout", m.dropout).probability("rnn_dropout", m.rnn_dropout)
      .probability("rnn_recurrent_dropout", m.rnn_recurrent_dropout);
  return k;
}

}  // namespace

Config default_config() {
  Config c;
  c.source = "<defaults>";
  return c;
}

namespace {

// Every size a kernel indexes must fit a 32-bit int (kernels index with int, and the networks'
// sizes are products formed in int): the largest weight matrix of each network (a recurrent
// layer's 4 gates x its width x the wider of its input and itself, counted generously as
// 4 x the network's widest size squared), the minibatch discriminator's T tensor and input
// layer, and the widest activation of a batch (batch x frames x 4 x the widest size). Each is
// counted in 64 bits and refused past 2^31 - 1 with the sizes that make it. What does fit int
// but not the device's memory is refused when it is allocated (backend/buffer.hpp).
void check_tensor_sizes(const Config& c, const std::string& source) {
  const config::NetworksConfig& n = c.networks;
  constexpr std::uint64_t kLimit = 2147483647;
  const auto refuse_past = [&](std::uint64_t elements, const std::string& what) {
    if (elements > kLimit) {
      throw ConfigError(source + ": " + what + " would hold " + std::to_string(elements) +
                        " elements, past the 2^31 - 1 that the kernels index; make those sizes smaller");
    }
  };
  const std::uint64_t batch = std::uint64_t(std::max(c.train.batch, 1)), frames = std::uint64_t(n.frames);
  const auto network = [&](const std::string& name, std::initializer_list<int> sizes) {
    std::uint64_t widest = 0;
    for (int v : sizes) widest = std::max<std::uint64_t>(widest, std::uint64_t(v));
    refuse_past(4 * widest * widest, "[" + name + "]: a weight matrix (4 gates x " + std::to_string(widest) + "^2)");
    refuse_past(batch * frames * 4 * widest, "[" + name + "]: an activation ([train] batch " + std::to_string(batch) +
                                                 " x [model] frames " + std::to_string(frames) + " x 4 x " +
                                                 std::to_string(widest) + ")");
  };
  const auto& g = n.generator;
  network("generator", {g.speech_features, g.dense, g.gru, 3 * g.joints});
  const auto& pc = n.phase_classifier;
  network("phase_classifier", {pc.inputs, pc.dense, pc.lstm, 2 * pc.bilstm, pc.classes});
  const auto& pd = n.phase_discriminator;
  network("phase_discriminator", {pc.classes + 3 * g.joints, pd.dense, 2 * pd.bilstm});
  for (const auto* m : {&n.motion_discriminator, &n.displacement_discriminator}) {
    network(m == &n.motion_discriminator ? "motion_discriminator" : "displacement_discriminator",
            {m->inputs, m->dense, m->lstm});
  }
  const auto& mb = n.minibatch_discriminator;
  const bool per_frame = mb.input == config::MinibatchDiscriminatorConfig::Input::Frames;
  const std::uint64_t sample = std::uint64_t(config::minibatch_sample_values(mb, n.frames));
  const std::string values = per_frame ? "features" : "features x frames";
  refuse_past(sample * std::uint64_t(mb.kernels) * std::uint64_t(mb.dims),
              "[minibatch_discriminator]: its tensor T (" + values + " x kernels x dims)");
  refuse_past((sample + std::uint64_t(mb.kernels)) * std::uint64_t(mb.dense),
              "[minibatch_discriminator]: its input layer ((" + values + " + kernels) x dense)");
  if (per_frame) {
    refuse_past(batch * frames * std::uint64_t(mb.kernels) * std::uint64_t(mb.dims),
                "[minibatch_discriminator]: its projections (batch x frames x kernels x dims)");
  }
  refuse_past(batch * batch * std::uint64_t(mb.kernels), "[minibatch_discriminator]: its distances (batch^2 x kernels)");
  network("minibatch_discriminator", {mb.dense, mb.hidden});
}

}  // namespace

Config parse_config(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw ConfigError(where(source, e.source()) + ": " + std::string(e.description()));
  }
  Config c = default_config();
  c.text = text;
  c.source = source;
  config::NetworksConfig& n = c.networks;
  std::map<std::string, Keys> tables;
  tables.emplace("model", Keys(source, "model").size("frames", n.frames, kMaxFrames).seed("seed", c.seed)
                              .choice("speech_frames", c.speech_frames.mode, {{"pick", config::SpeechFrames::Pick}, {"mean", config::SpeechFrames::Mean}})
                              .size("speech_window", c.speech_frames.window, kMaxSpeechWindow)
                              .nonnegative("warmup_frames", c.warmup_frames));
  {
    auto& g = n.generator;
    Keys k(source, "generator");
    k.size("speech_features", g.speech_features).size("dense", g.dense).size("gru", g.gru)
        .size("joints", g.joints).probability("dropout_pretrain", g.dropout_pretrain)
        .probability("dropout_adversarial", g.dropout_adversarial)
        .probability("gru_dropout_pretrain", g.gru_dropout_pretrain)
        .probability("gru_dropout_adversarial", g.gru_dropout_adversarial)
        .probability("gru_recurrent_dropout", g.gru_recurrent_dropout);
    tables.emplace("generator", k);
  }
  {
    auto& p = n.phase_classifier;
    Keys k(source, "phase_classifier");
    k.size("inputs", p.inputs).boolean("pitch", p.pitch).size("dense", p.dense).size("lstm", p.lstm)
        .size("bilstm", p.bilstm).size("classes", p.classes).probability("dropout", p.dropout);
    tables.emplace("phase_classifier", k);
  }
  {
    auto& p = n.phase_discriminator;
    Keys k(source, "phase_discriminator");
    k.size("dense", p.dense).size("bilstm", p.bilstm).probability("dropout", p.dropout)
        .probability("rnn_dropout", p.rnn_dropout).probability("rnn_recurrent_dropout", p.rnn_recurrent_dropout);
    tables.emplace("phase_discriminator", k);
  }
  tables.emplace("motion_discriminator", motion_keys(source, "motion_discriminator", n.motion_discriminator));
  tables.emplace("displacement_discriminator",
                 motion_keys(source, "displacement_discriminator", n.displacement_discriminator));
  {
    auto& m = n.minibatch_discriminator;
    Keys k(source, "minibatch_discriminator");
    k.size("features", m.features).size("kernels", m.kernels).size("dims", m.dims)
        .size("dense", m.dense).probability("dropout", m.dropout).size("hidden", m.hidden)
        .boolean("raw_input", m.raw_input).choice("input", m.input, {{"window", config::MinibatchDiscriminatorConfig::Input::Window},
                                   {"frames", config::MinibatchDiscriminatorConfig::Input::Frames}});
    tables.emplace("minibatch_discriminator", k);
  }

  {
    auto& f = c.features;
    Keys k(source, "features");
    k.size("sample_rate", f.sample_rate, 192000).size("window", f.window, 65536).size("hop", f.hop, 65536)
        .number("preemphasis", f.preemphasis, 0.0, 1.0).size("fft_size", f.fft_size, 65536)
        .size("mel_filters", f.mel_filters, 1024).size("coefficients", f.coefficients, 1024)
        .positive("lifter", f.lifter).number("mel_low", f.mel_low, 0.0, 1e6)
        .number("mel_high", f.mel_high, 0.0, 1e6).choice("pitch_method", f.pitch_method, {"yin", "yinfft", "yinfast", "mcomb", "fcomb", "schmitt", "specacf"})
        .size("pitch_buffer", f.pitch_buffer, 65536).number("pitch_tolerance", f.pitch_tolerance, 0.0, 1.0)
        .number("pitch_silence", f.pitch_silence, -200.0, 0.0).number("voicing_confidence", f.voicing_confidence, 0.0, 1.0)
        .number("f0_min", f.f0_min, 1.0, 1e5).number("f0_max", f.f0_max, 1.0, 1e5)
        .positive("min_voiced_frames", f.min_voiced_frames).nonnegative("octave_window", f.octave_window)
        .number("octave_threshold", f.octave_threshold, 0.1, 10.0);
    tables.emplace("features", k);
  }

  {
    auto& d = c.data;
    Keys k(source, "data");
    k.text("joint_map", d.joint_map).number("length_tolerance", d.length_tolerance, 0.0, 3600.0)
        .nonnegative("validation_segments", d.validation_segments)
        .number("validation_seconds", d.validation_seconds, 1.0, 36000.0).text("annotation_tier", d.annotation_tier)
        .boolean("allow_narrowband", d.allow_narrowband);
    tables.emplace("data", k);
  }

  {
    Keys k(source, "skeleton");
    k.joint_list("arm_joints", c.skeleton.arm_joints).joint_pairs("finger_pairs", c.skeleton.finger_pairs);
    tables.emplace("skeleton", k);
  }

  {
    auto& t = c.train;
    Keys k(source, "train");
    k.size("batch", t.batch, kMaxBatch).positive("log_every", t.log_every).positive("checkpoint_every", t.checkpoint_every);
    tables.emplace("train", k);
    Keys kc(source, "train.classifier");
    kc.nonnegative("steps", t.classifier.steps).number("learning_rate", t.classifier.learning_rate, 1e-9, 10.0)
        .choice("class_weights", t.classifier.class_weights, {"none", "balanced"})
        .positive("validate_every", t.classifier.validate_every);
    tables.emplace("train.classifier", kc);
    Keys kp(source, "train.pretrain");
    kp.nonnegative("steps", t.pretrain.steps).number("learning_rate", t.pretrain.learning_rate, 1e-9, 10.0)
        .positive("history_every", t.pretrain.history_every)
        .number("velocity_weight", t.pretrain.velocity_weight, 0.0, 1e6);
    tables.emplace("train.pretrain", kp);
    Keys kf(source, "train.phase_pretrain");
    kf.number("learning_rate", t.phase_pretrain.learning_rate, 1e-9, 10.0)
        .number("accuracy", t.phase_pretrain.accuracy, 0.0, 1.0).positive("streak", t.phase_pretrain.streak)
        .nonnegative("max_steps", t.phase_pretrain.max_steps);
    tables.emplace("train.phase_pretrain", kf);
    Keys km(source, "train.motion_pretrain");
    km.nonnegative("steps", t.motion_pretrain.steps)
        .number("discriminator_learning_rate", t.motion_pretrain.discriminator_learning_rate, 1e-9, 10.0)
        .number("generator_learning_rate", t.motion_pretrain.generator_learning_rate, 1e-9, 10.0);
    tables.emplace("train.motion_pretrain", km);
    auto& a = t.adversarial;
    Keys ka(source, "train.adversarial");
    ka.nonnegative("steps", a.steps).number("generator_learning_rate", a.generator_learning_rate, 1e-9, 10.0)
        .number("discriminator_learning_rate", a.discriminator_learning_rate, 1e-9, 10.0)
        .number("weight_phase", a.weight_phase, 0.0, 1e6).number("weight_motion", a.weight_motion, 0.0, 1e6)
        .number("weight_minibatch", a.weight_minibatch, 0.0, 1e6)
        .number("weight_displacement", a.weight_displacement, 0.0, 1e6)
        .positive("objective_every", a.objective_every).number("mse_weight", a.mse_weight, 0.0, 1e6)
        .number("continuity_weight", a.continuity_weight, 0.0, 1e6).number("finger_weight", a.finger_weight, 0.0, 1e6)
        .number("velocity_weight", a.velocity_weight, 0.0, 1e6)
        .choice("objective_optimizer", a.objective_optimizer,
                {{"shared", AdversarialConfig::ObjectiveOptimizer::Shared}, {"own", AdversarialConfig::ObjectiveOptimizer::Own}})
        .number("discriminator_ceiling", a.discriminator_ceiling, 0.5, 1.0);
    tables.emplace("train.adversarial", ka);
  }

  for (auto&& [k, v] : root) {
    if (k.str() == "train" && v.is_table()) {
      // [train] holds its own keys and the stage tables [train.classifier], ...
      toml::table own;
      for (auto&& [sk, sv] : *v.as_table()) {
        if (!sv.is_table()) {
          own.insert(sk, sv);
          continue;
        }
        auto sub = tables.find("train." + std::string(sk.str()));
        if (sub == tables.end()) {
          throw ConfigError(where(source, sk.source()) + ": unknown table [train." + io::shortened(std::string(sk.str())) + "]");
        }
        sub->second.apply(*sv.as_table());
      }
      tables.at("train").apply(own);
      continue;
    }
    auto it = tables.find(std::string(k.str()));
    if (it == tables.end()) {
      throw ConfigError(where(source, k.source()) + ": unknown table [" + io::shortened(std::string(k.str())) + "]");
    }
    if (!v.is_table()) {
      throw ConfigError(where(source, k.source()) + ": '" + io::shortened(std::string(k.str())) + "' must be a table");
    }
    it->second.apply(*v.as_table());
  }
  const int arm = 3 * static_cast<int>(c.skeleton.arm_joints.size());
  const int joints = 3 * n.generator.joints;
  const auto agree = [&](int have, int want, const std::string& what) {
    if (have != want) {
      throw ConfigError(source + ": " + what + " is " + std::to_string(have) + ", but must be " + std::to_string(want));
    }
  };
  agree(n.phase_classifier.inputs, arm + (n.phase_classifier.pitch ? 1 : 0),
        n.phase_classifier.pitch ? "[phase_classifier] inputs (3 x [skeleton] arm_joints + F0)"
                                 : "[phase_classifier] inputs (3 x [skeleton] arm_joints; pitch = false)");
  agree(n.displacement_discriminator.inputs, arm, "[displacement_discriminator] inputs (3 x [skeleton] arm_joints)");
  agree(n.motion_discriminator.inputs, joints + n.generator.speech_features,
        "[motion_discriminator] inputs (3 x [generator] joints + speech_features)");
  agree(n.minibatch_discriminator.features, joints, "[minibatch_discriminator] features (3 x [generator] joints)");
  if (n.generator.joints != config::kModelJoints) {
    throw ConfigError(source + ": [generator] joints must be " + std::to_string(config::kModelJoints) +
                      " (the model joints the data pipeline produces), got " + std::to_string(n.generator.joints));
  }
  const auto& adv = c.train.adversarial;
  if (adv.weight_phase + adv.weight_motion + adv.weight_minibatch + adv.weight_displacement <= 0) {
    throw ConfigError(source + ": [train.adversarial] the four discriminator weights add up to 0 (eq. 3 needs one)");
  }
  if (c.speech_frames.window % 2 == 0) {
    throw ConfigError(source + ": [model] speech_window must be odd (frames centred on each 20 fps frame), got " +
                      std::to_string(c.speech_frames.window));
  }
  if (n.phase_classifier.classes != 4 && n.phase_classifier.classes != 6) {
    throw ConfigError(source + ": [phase_classifier] classes must be 4 or 6 (paper §4.1), got " +
                      std::to_string(n.phase_classifier.classes));
  }
  check_tensor_sizes(c, source);
  return c;
}

config::JointMap load_joint_map(const std::string& path) {
  std::string text;
  try {
    text = io::read_small_file(path, "a joint map (TOML)");
  } catch (const io::InputError& e) {
    throw ConfigError(e.what());
  }
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw ConfigError(where(path, e.source()) + ": " + std::string(e.description()));
  }
  config::JointMap map;
  map.source = path;
  const auto& names = config::model_joint_names();
  std::array<bool, config::kModelJoints> seen{};
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    if (key == "name" || key == "root") {
      const auto t = v.value_exact<std::string>();
      if (!t) throw ConfigError(where(path, v.source()) + ": " + key + " must be a string");
      (key == "name" ? map.name : map.root) = *t;
    } else if (key == "scale") {
      const auto d = v.value<double>();
      if (!d || !std::isfinite(*d) || !(*d >= 1e-6 && *d <= 1e6)) {
        throw ConfigError(where(path, v.source()) + ": scale must be a finite number in [1e-6, 1e6] (centimetres per file unit)");
      }
      map.scale = *d;
    } else if (key == "hold_frames") {
      const auto i = v.value_exact<std::int64_t>();
      if (!i || *i < 0 || *i > 1000) throw ConfigError(where(path, v.source()) + ": hold_frames must be an integer in [0, 1000]");
      map.hold_frames = static_cast<int>(*i);
    } else if (key == "joints" && v.is_table()) {
      for (auto&& [jk, jv] : *v.as_table()) {
        const std::string joint = io::shortened(std::string(jk.str()));
        int m = -1;
        for (int i = 0; i < config::kModelJoints; ++i)
          if (joint == names[size_t(i)]) m = i;
        if (m < 0) throw ConfigError(where(path, jk.source()) + ": '" + joint + "' is not one of the 21 model joints");
        std::vector<std::string>& out = map.joints[size_t(m)];
        if (const auto t = jv.value_exact<std::string>()) {
          out.push_back(*t);
        } else if (const toml::array* a = jv.as_array()) {
          for (const toml::node& e : *a) {
            const auto t = e.value_exact<std::string>();
            if (!t) throw ConfigError(where(path, e.source()) + ": " + joint + ": candidates must be strings");
            out.push_back(*t);
          }
        }
        if (out.empty()) throw ConfigError(where(path, jv.source()) + ": " + joint + " must be a joint name or a list of them");
        seen[size_t(m)] = true;
      }
    } else {
      throw ConfigError(where(path, k.source()) + ": unknown key '" + io::shortened(key) + "' in the joint map");
    }
  }
  if (map.name.empty()) throw ConfigError(path + ": the joint map has no name");
  for (int m = 0; m < config::kModelJoints; ++m) {
    if (!seen[size_t(m)]) throw ConfigError(path + ": [joints] has no entry for " + names[size_t(m)]);
  }
  return map;
}

std::string joint_map_path(const Config& config, const std::string& name_or_path) {
  namespace fs = std::filesystem;
  const fs::path base = config.source == "<defaults>" ? fs::current_path() : fs::path(config.source).parent_path();
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".toml");
  if (is_path) {
    const fs::path p(name_or_path);
    return (p.is_absolute() ? p : base / p).string();
  }
  std::vector<fs::path> tried = {base / "joint_maps" / (name_or_path + ".toml"),
                                 fs::path(io::resource_dir("configs")) / "joint_maps" / (name_or_path + ".toml")};
  for (const fs::path& p : tried)
    if (fs::exists(p)) return p.string();
  throw ConfigError(config.source + ": no joint map '" + name_or_path + "' (looked for " + tried[0].string() +
                    " and " + tried[1].string() + ")");
}

Config load_config(const std::string& path) {
  try {
    return parse_config(io::read_small_file(path, "a config file (TOML)"), path);
  } catch (const io::InputError& e) {
    throw ConfigError(e.what());
  }
}

}  // namespace gesturecl::config
