// The TOML configuration (train/config.hpp): configs/paper.toml states exactly the built-in
// defaults, a file overrides only what it states, and bad files are refused with the file,
// line and key.
#include <gtest/gtest.h>

#include "train/config.hpp"
#include "tests/test_files.hpp"


namespace gesturecl {
namespace {

// Every field, so that a field added to the struct but not to the comparison shows here.
std::string describe(const train::Config& c) {
  const nn::NetworksConfig& n = c.networks;
  std::ostringstream s;
  const auto& g = n.generator;
  s << n.frames << " " << c.seed << " | " << g.speech_features << " " << g.dense << " " << g.gru << " "
    << g.joints << " " << g.dropout_pretrain << " " << g.dropout_adversarial << " " << g.gru_dropout_pretrain
    << " " << g.gru_dropout_adversarial << " " << g.gru_recurrent_dropout << " | ";
  const auto& p = n.phase_classifier;
  s << p.inputs << " " << p.dense << " " << p.lstm << " " << p.bilstm << " " << p.classes << " " << p.dropout << " | ";
  const auto& d = n.phase_discriminator;
  s << d.dense << " " << d.bilstm << " " << d.dropout << " " << d.rnn_dropout << " " << d.rnn_recurrent_dropout << " | ";
  for (const auto* m : {&n.motion_discriminator, &n.displacement_discriminator})
    s << m->inputs << " " << m->dense << " " << m->lstm << " " << m->dropout << " " << m->rnn_dropout << " "
      << m->rnn_recurrent_dropout << " | ";
  const auto& b = n.minibatch_discriminator;
  s << b.features << " " << b.kernels << " " << b.dims << " " << b.dense << " " << b.dropout << " | ";
  const auto& f = c.features;
  s << f.sample_rate << " " << f.window << " " << f.hop << " " << f.preemphasis << " " << f.fft_size << " "
    << f.mel_filters << " " << f.coefficients << " " << f.lifter << " " << f.mel_low << " " << f.mel_high << " "
    << f.pitch_method << " " << f.pitch_buffer << " " << f.voicing_confidence << " " << f.f0_min << " " << f.f0_max
    << " | ";
  const auto& dc = c.data;
  s << dc.joint_map << " " << dc.length_tolerance << " " << dc.validation_segments << " " << dc.validation_seconds << " '"
    << dc.annotation_tier << "' |";
  for (int j : c.skeleton.arm_joints) s << " " << j;
  s << " |";
  for (int j : c.skeleton.finger_pairs) s << " " << j;
  return s.str();
}

TEST(Config, PaperTomlStatesTheDefaults) {
  const train::Config paper = train::load_config(GESTURECL_SOURCE_DIR "/configs/paper.toml");
  EXPECT_EQ(describe(paper), describe(train::default_config()));
  EXPECT_EQ(paper.networks.generator.dense, 256);
  EXPECT_EQ(paper.networks.minibatch_discriminator.kernels, 300);
  EXPECT_NE(paper.text.find("[generator]"), std::string::npos);
}

TEST(Config, AFileOverridesOnlyWhatItStates) {
  const train::Config c = train::parse_config(
      "[generator]\ngru = 64\n[phase_classifier]\nclasses = 6\n[features]\npitch_method = \"yinfft\"\n"
      "[skeleton]\nfinger_pairs = [[\"right_index_tip\", \"right_wrist\"]]\n", "x.toml");
  train::Config want = train::default_config();
  want.features.pitch_method = "yinfft";
  want.skeleton.finger_pairs = {17, 15};
  want.networks.generator.gru = 64;
  want.networks.phase_classifier.classes = 6;
  EXPECT_EQ(describe(c), describe(want));
}

void expect_error(const std::string& text, const std::string& message) {
  testing::expect_refusal<train::ConfigError>([&] { train::parse_config(text, "bad.toml"); }, {message});
}

TEST(Config, BadFilesAreRefusedWithFileLineAndKey) {
  expect_error("[generator]\ndense = 256\ngru_size = 3\n", "bad.toml:3:1: unknown key 'gru_size' in [generator]");
  expect_error("[generatr]\n", "bad.toml:1:2: unknown table [generatr]");
  expect_error("[generator]\ndense = \"big\"\n", "bad.toml:2:9: [generator] dense must be an integer");
  expect_error("[generator]\ndense = 2.5\n", "[generator] dense must be an integer");
  expect_error("[generator]\ndense = 0\n", "dense must be in [1, 1000000], got 0");
  expect_error("[motion_discriminator]\ndropout = 1.0\n", "[motion_discriminator] dropout must be a drop probability in [0, 1)");
  expect_error("[phase_classifier]\nclasses = 5\n", "classes must be 4 or 6");
  expect_error("[generator\n", "bad.toml:1:");
  expect_error("[features]\npitch_method = \"crepe\"\n", "pitch_method must be one of yin, yinfft");
  expect_error("[skeleton]\narm_joints = [\"left_elbow\", \"left_knee\"]\n", "arm_joints: 'left_knee' is not one of the 21 model joints");
  expect_error("[skeleton]\narm_joints = [\"left_elbow\", \"left_wrist\"]\n",
               "[phase_classifier] inputs (3 x [skeleton] arm_joints + F0) is 49, but must be 7");
  expect_error("[skeleton]\nfinger_pairs = [[\"left_thumb_tip\"]]\n", "finger_pairs: each entry must be [fingertip, wrist]");
  expect_error("[generator]\nspeech_features = 30\n", "[motion_discriminator] inputs (3 x [generator] joints + speech_features) is 90, but must be 93");
  expect_error("[features]\npreemphasis = 1.5\n", "preemphasis must be in [0.000000, 1.000000], got 1.5");
  EXPECT_THROW(train::load_config("/nonexistent/x.toml"), train::ConfigError);
}

}  // namespace
}  // namespace gesturecl
