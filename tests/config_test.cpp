// The TOML configuration (config/config.hpp): configs/paper.toml states exactly the built-in
// defaults, a file overrides only what it states, and bad files are refused with the file,
// line and key.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>

#include "config/config.hpp"
#include "tests/test_files.hpp"


namespace gesturecl {
namespace {

// Every field, so that a field added to the struct but not to the comparison shows here.
std::string describe(const config::Config& c) {
  const config::NetworksConfig& n = c.networks;
  std::ostringstream s;
  const auto& g = n.generator;
  s << n.frames << " " << c.seed << " " << int(c.speech_frames.mode) << " " << c.speech_frames.window << " " << c.warmup_frames << " | " << g.speech_features << " " << g.dense << " " << g.gru << " "
    << g.joints << " " << g.dropout_pretrain << " " << g.dropout_adversarial << " " << g.gru_dropout_pretrain
    << " " << g.gru_dropout_adversarial << " " << g.gru_recurrent_dropout << " | ";
  const auto& p = n.phase_classifier;
  s << p.inputs << " " << p.pitch << " " << p.dense << " " << p.lstm << " " << p.bilstm << " " << p.classes << " " << p.dropout << " | ";
  const auto& d = n.phase_discriminator;
  s << d.dense << " " << d.bilstm << " " << d.dropout << " " << d.rnn_dropout << " " << d.rnn_recurrent_dropout << " | ";
  for (const auto* m : {&n.motion_discriminator, &n.displacement_discriminator})
    s << m->inputs << " " << m->dense << " " << m->lstm << " " << m->dropout << " " << m->rnn_dropout << " "
      << m->rnn_recurrent_dropout << " | ";
  const auto& b = n.minibatch_discriminator;
  s << b.features << " " << b.kernels << " " << b.dims << " " << b.dense << " " << b.dropout << " " << b.hidden << " " << b.raw_input << " "
    << int(b.input) << " | ";
  const auto& f = c.features;
  s << f.sample_rate << " " << f.window << " " << f.hop << " " << f.preemphasis << " " << f.fft_size << " "
    << f.mel_filters << " " << f.coefficients << " " << f.lifter << " " << f.mel_low << " " << f.mel_high << " "
    << f.pitch_method << " " << f.pitch_buffer << " " << f.voicing_confidence << " " << f.f0_min << " " << f.f0_max
    << " | ";
  const auto& dc = c.data;
  s << dc.joint_map << " " << dc.length_tolerance << " " << dc.validation_segments << " " << dc.validation_seconds << " '"
    << dc.annotation_tier << "' |";
  const auto& t = c.train;
  s << t.batch << " " << t.log_every << " " << t.checkpoint_every << " " << t.classifier.steps << " "
    << t.classifier.learning_rate << " " << t.classifier.class_weights << " " << t.classifier.validate_every << " "
    << t.pretrain.steps << " " << t.pretrain.learning_rate << " " << t.pretrain.history_every << " " << t.pretrain.velocity_weight << " "
    << t.phase_pretrain.learning_rate << " " << t.phase_pretrain.accuracy << " " << t.phase_pretrain.streak << " "
    << t.phase_pretrain.max_steps << " " << t.motion_pretrain.steps << " " << t.motion_pretrain.discriminator_learning_rate
    << " " << t.motion_pretrain.generator_learning_rate << " ";
  const auto& a = t.adversarial;
  s << a.steps << " " << a.generator_learning_rate << " " << a.discriminator_learning_rate << " " << a.weight_phase << " "
    << a.weight_motion << " " << a.weight_minibatch << " " << a.weight_displacement << " " << a.objective_every << " "
    << a.mse_weight << " " << a.continuity_weight << " " << a.finger_weight << " " << a.velocity_weight << " "
    << a.discriminator_ceiling << " " << int(a.objective_optimizer) << " |";
  for (int j : c.skeleton.arm_joints) s << " " << j;
  s << " |";
  for (int j : c.skeleton.finger_pairs) s << " " << j;
  return s.str();
}

TEST(Config, PaperTomlStatesTheDefaults) {
  const config::Config paper = config::load_config(GESTURECL_SOURCE_DIR "/configs/paper.toml");
  EXPECT_EQ(describe(paper), describe(config::default_config()));
  EXPECT_EQ(paper.networks.generator.dense, 256);
  EXPECT_EQ(paper.networks.minibatch_discriminator.kernels, 300);
  EXPECT_NE(paper.text.find("[generator]"), std::string::npos);
}

TEST(Config, AFileOverridesOnlyWhatItStates) {
  const config::Config c = config::parse_config(
      "[generator]\ngru = 64\n[phase_classifier]\nclasses = 6\n[features]\npitch_method = \"yinfft\"\n"
      "[skeleton]\nfinger_pairs = [[\"right_index_tip\", \"right_wrist\"]]\n", "x.toml");
  config::Config want = config::default_config();
  want.features.pitch_method = "yinfft";
  want.skeleton.finger_pairs = {17, 15};
  want.networks.generator.gru = 64;
  want.networks.phase_classifier.classes = 6;
  EXPECT_EQ(describe(c), describe(want));
}

void expect_error(const std::string& text, const std::string& message) {
  testing::expect_refusal<config::ConfigError>([&] { config::parse_config(text, "bad.toml"); }, {message});
}

TEST(Config, BadFilesAreRefusedWithFileLineAndKey) {
  expect_error("[generator]\ndense = 256\ngru_size = 3\n", "bad.toml:3:1: unknown key 'gru_size' in [generator]");
  expect_error("[generatr]\n", "bad.toml:1:2: unknown table [generatr]");
  expect_error("[generator]\ndense = \"big\"\n", "bad.toml:2:9: [generator] dense must be an integer");
  expect_error("[generator]\ndense = 2.5\n", "[generator] dense must be an integer");
  expect_error("[generator]\ndense = 0\n", "dense must be in [1, 4096], got 0");
  expect_error("[motion_discriminator]\ndropout = 1.0\n", "[motion_discriminator] dropout must be a drop probability in [0, 1)");
  expect_error("[phase_classifier]\nclasses = 5\n", "classes must be 4 or 6");
  expect_error("[generator\n", "bad.toml:1:");
  expect_error("[features]\npitch_method = \"crepe\"\n", "pitch_method must be one of yin, yinfft");
  expect_error("[skeleton]\narm_joints = [\"left_elbow\", \"left_knee\"]\n", "arm_joints: 'left_knee' is not one of the 21 model joints");
  expect_error("[skeleton]\narm_joints = [\"left_elbow\", \"left_wrist\"]\n",
               "[phase_classifier] inputs (3 x [skeleton] arm_joints + F0) is 49, but must be 7");
  expect_error("[skeleton]\nfinger_pairs = [[\"left_thumb_tip\"]]\n", "finger_pairs: each entry must be [fingertip, wrist]");
  expect_error("[generator]\nspeech_features = 30\n", "[motion_discriminator] inputs (3 x [generator] joints + speech_features) is 90, but must be 93");
  expect_error("[features]\npreemphasis = 1.5\n", "preemphasis must be in [0, 1], got 1.5");
  expect_error("[phase_classifier]\npitch = false\n",
               "[phase_classifier] inputs (3 x [skeleton] arm_joints; pitch = false) is 49, but must be 48");
  expect_error("[phase_classifier]\npitch = 1\n", "[phase_classifier] pitch must be true or false");
  expect_error("[train.pretraining]\nsteps = 3\n", "unknown table [train.pretraining]");
  expect_error("[train.adversarial]\nweight_phase = 0\nweight_motion = 0\nweight_minibatch = 0\nweight_displacement = 0\n",
               "the four discriminator weights add up to 0");
  expect_error("[train]\nbatch = 0\n", "[train] batch must be in [1, 4096]");
  expect_error("[train.classifier]\nclass_weights = \"inverse\"\n", "class_weights must be one of none, balanced");
  expect_error("[minibatch_discriminator]\ninput = \"frame\"\n", "input must be one of window, frames, got 'frame'");
  expect_error("[train.adversarial]\nobjective_optimizer = 1\n", "[train.adversarial] objective_optimizer must be a string");
  expect_error("[train.adversarial]\ndiscriminator_ceiling = 0.4\n", "discriminator_ceiling must be in");
  expect_error("[model]\nwarmup_frames = -1\n", "warmup_frames");
  EXPECT_THROW(config::load_config("/nonexistent/x.toml"), config::ConfigError);
}

TEST(Config, TrainTablesOverrideTheirKeys) {
  const config::Config c = config::parse_config("[train]\nbatch = 8\n[train.adversarial]\nsteps = 7\n", "x.toml");
  EXPECT_EQ(c.train.batch, 8);
  EXPECT_EQ(c.train.adversarial.steps, 7);
  EXPECT_EQ(c.train.pretrain.steps, config::default_config().train.pretrain.steps);
  // configs/demo.toml and configs/mid.toml are valid configs.
  EXPECT_NO_THROW(config::load_config(GESTURECL_SOURCE_DIR "/configs/demo.toml"));
  EXPECT_NO_THROW(config::load_config(GESTURECL_SOURCE_DIR "/configs/mid.toml"));
}

// Table 3: the classifier without pitch takes the 48 offsets alone.
TEST(Config, ClassifierWithoutPitch) {
  const config::Config c = config::parse_config("[phase_classifier]\npitch = false\ninputs = 48\n", "x.toml");
  EXPECT_FALSE(c.networks.phase_classifier.pitch);
  EXPECT_EQ(c.networks.phase_classifier.inputs, 48);
  EXPECT_TRUE(config::default_config().networks.phase_classifier.pitch);
}

// Every value the paper does not give says so in configs/paper.toml, and docs/configuration.md's list of
// choices names each one. The keys below are those our reading of the paper finds no source for
// (Figure 4 and Figure 6 b are lost from its text; §3.1 gives only the window, hop and counts).
TEST(Config, EveryGuessedValueIsMarkedNotInThePaper) {
  const std::vector<std::string> guessed = {
      "[model] seed", "[model] speech_frames", "[model] speech_window", "[model] warmup_frames", "[data] joint_map", "[data] length_tolerance", "[data] annotation_tier", "[data] allow_narrowband",
      "[features] sample_rate", "[features] preemphasis", "[features] fft_size", "[features] mel_filters",
      "[features] lifter", "[features] mel_low", "[features] mel_high", "[features] pitch_method",
      "[features] pitch_buffer", "[features] pitch_tolerance", "[features] pitch_silence",
      "[features] voicing_confidence", "[features] f0_min", "[features] f0_max", "[features] min_voiced_frames",
      "[features] octave_window", "[features] octave_threshold",
      "[generator] gru_recurrent_dropout", "[phase_classifier] dense", "[phase_classifier] lstm",
      "[phase_classifier] bilstm", "[phase_classifier] dropout", "[minibatch_discriminator] dims",
      "[minibatch_discriminator] dense", "[minibatch_discriminator] dropout", "[minibatch_discriminator] hidden",
      "[minibatch_discriminator] input", "[minibatch_discriminator] raw_input",
      "[train] batch", "[train] log_every", "[train] checkpoint_every", "[train.classifier] steps",
      "[train.classifier] learning_rate", "[train.classifier] class_weights", "[train.classifier] validate_every",
      "[train.pretrain] steps", "[train.pretrain] learning_rate", "[train.pretrain] history_every",
      "[train.pretrain] velocity_weight",
      "[train.phase_pretrain] learning_rate", "[train.phase_pretrain] max_steps", "[train.motion_pretrain] steps",
      "[train.motion_pretrain] discriminator_learning_rate", "[train.motion_pretrain] generator_learning_rate",
      "[train.adversarial] steps", "[train.adversarial] generator_learning_rate",
      "[train.adversarial] discriminator_learning_rate", "[train.adversarial] mse_weight",
      "[train.adversarial] continuity_weight", "[train.adversarial] finger_weight",
      "[train.adversarial] velocity_weight", "[train.adversarial] objective_optimizer", "[train.adversarial] objective_every",
      "[train.adversarial] discriminator_ceiling"};
  std::ifstream in(GESTURECL_SOURCE_DIR "/configs/paper.toml");
  std::map<std::string, std::string> comment;  // "[table] key" -> its line's comment
  std::string table, line;
  while (std::getline(in, line)) {
    if (line.rfind("[", 0) == 0) table = line.substr(0, line.find(']') + 1);
    const auto eq = line.find(" = ");
    if (eq == std::string::npos || line[0] == ' ' || line[0] == '#') continue;
    const auto hash = line.find('#');
    comment[table + " " + line.substr(0, line.find_first_of(" =", 0))] = hash == std::string::npos ? "" : line.substr(hash);
  }
  std::ifstream readme_in(GESTURECL_SOURCE_DIR "/docs/configuration.md");
  const std::string readme((std::istreambuf_iterator<char>(readme_in)), std::istreambuf_iterator<char>());
  for (const std::string& key : guessed) {
    ASSERT_TRUE(comment.count(key)) << key << " is not in configs/paper.toml";
    EXPECT_NE(comment[key].find("not in the paper"), std::string::npos) << key << ": " << comment[key];
    EXPECT_NE(readme.find("`" + key + "`"), std::string::npos) << key << " is missing from docs/configuration.md";
  }
  for (const auto& [key, text] : comment) {
    if (text.find("not in the paper") == std::string::npos) continue;
    EXPECT_NE(std::find(guessed.begin(), guessed.end(), key), guessed.end())
        << key << " is marked \"not in the paper\" but is not in this test's list";
  }
}

}  // namespace
}  // namespace gesturecl
