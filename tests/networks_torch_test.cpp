// PyTorch interop of the checkpoints: gesturecl saves the six networks, runs each in inference
// mode on an input, and scripts/gesturecl_torch.py (Debian's python3-torch, float64, run with
// /usr/bin/python3) loads the same checkpoint into its own definitions of the networks, runs
// them on the same inputs and compares every output. Batch-norm running statistics are moved
// away from their initial values first, so that they matter. Skipped, with the reason, where
// python3-torch is missing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "config/model_skeleton.hpp"
#include "nn/checkpoint.hpp"
#include "nn/networks/discriminator_inputs.hpp"
#include "io/safetensors.hpp"
#include "tests/network_test_util.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/test_files.hpp"


namespace gesturecl {
namespace {

using namespace testing;

bool torch_available() {
  return std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") == 0;
}

// config_text: the TOML stored in the checkpoint (the twin reads [phase_classifier] pitch from it).
void check_against_torch(const config::NetworksConfig& config, int B, const std::string& label,
                         const std::string& config_text = "# test\n") {
  if (!torch_available()) GTEST_SKIP() << "python3-torch is not installed for /usr/bin/python3 (scripts/install-deps.sh installs it)";
  Context& ctx = test_context();
  const int T = config.frames;
  nn::Networks nets(ctx, config);
  nets.init(3);
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("gesturecl_interop_" + label + "_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  io::TensorFile inputs, outputs;
  std::uint32_t seed = 10;
  for (NetCase& c : net_cases(nets, T, B)) {
    // Inputs in [0, 1) (class probabilities and offsets are of that order).
    const std::vector<double> x = random_values(size_t(T) * B * c.in_features, seed++, 0.0, 1.0);
    Buffer<float> xd(ctx, to_float(x));
    for (std::uint32_t s = 0; s < 3; ++s) c.forward(xd, true, {5, s, 0});  // move the running stats
    c.forward(xd, false, {});
    std::vector<float> out = c.output().download();
    out.resize(c.out_count);
    inputs.tensors[c.name + ".x"] = {{T, B, c.in_features}, x, "F32"};
    outputs.tensors[c.name + ".out"] = {{long(c.out_count)}, to_double(out), "F32"};
  }
  // With the model's joints and speech features, the classifier's input is also built from
  // motion and speech, on the device here and by the twin there, so the pitch switch is
  // checked end to end.
  const bool joint_sized = config.generator.joints == config::kModelJoints && config.generator.speech_features == 27 &&
                           config.phase_classifier.inputs == 3 * config::kArmJoints + (config.phase_classifier.pitch ? 1 : 0);
  if (joint_sized) {
    const int J = 3 * config::kModelJoints, S = 27;
    const std::vector<double> y = random_values(size_t(T) * B * J, 90, -1.0, 1.0);
    const std::vector<double> s = random_values(size_t(T) * B * S, 91, -1.0, 1.0);
    Buffer<float> yd(ctx, to_float(y)), sd(ctx, to_float(s));
    nn::DiscriminatorInputs di(ctx, config::arm_joint_columns(), J, S, config.phase_classifier.pitch);
    Buffer<float> cin(ctx, size_t(T) * B * di.classifier_features());
    di.classifier(cin, yd, sd, T, B);
    nets.phase_classifier.forward(cin, T, B, false);
    std::vector<float> p = nets.phase_classifier.probabilities().download();
    p.resize(size_t(T) * B * nets.phase_classifier.classes());
    inputs.tensors["motion"] = {{T, B, J}, y, "F32"};
    inputs.tensors["speech"] = {{T, B, S}, s, "F32"};
    std::vector<double> cols;
    for (int c : config::arm_joint_columns()) cols.push_back(c);
    inputs.tensors["arm_columns"] = {{long(cols.size())}, cols, "F32"};
    outputs.tensors["phase_classifier.from_motion"] = {{long(p.size())}, to_double(p), "F32"};
  }
  const std::string ckpt = dir + "/networks.safetensors", in = dir + "/inputs.safetensors",
                    out = dir + "/outputs.safetensors";
  nn::save_checkpoint(ckpt, nets.all(), checkpoint_info(config_text, "test", 0));
  io::write_safetensors(in, inputs);
  io::write_safetensors(out, outputs);
  // Float32 against float64 through up to 100 recurrent steps: 5e-7 was the largest difference
  // measured (the minibatch discriminator at the paper sizes).
  const std::string cmd = std::string("/usr/bin/python3 ") + GESTURECL_SOURCE_DIR +
                          "/scripts/gesturecl_torch.py compare " + ckpt + " " + in + " " + out +
                          " --abs 1e-5 --rel 1e-4";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::filesystem::remove_all(dir);
}

TEST(NetworksTorch, SmallNetworksMatchPyTorch) {
  config::NetworksConfig c = tiny_config(20);
  c.generator.speech_features = 27;
  c.generator.dense = 32;
  c.generator.gru = 24;
  c.generator.joints = 21;
  c.phase_classifier.classes = 6;
  c.phase_classifier.inputs = 49;
  c.minibatch_discriminator.kernels = 30;
  c.minibatch_discriminator.dims = 5;
  c.minibatch_discriminator.hidden = 9;
  check_against_torch(c, 5, "small");
}

// Table 3's classifier: 48 offsets, no F0; the twin reads pitch = false from the stored config.
TEST(NetworksTorch, ClassifierWithoutPitchMatchesPyTorch) {
  config::NetworksConfig c = tiny_config(20);
  c.generator.speech_features = 27;
  c.generator.joints = 21;
  c.phase_classifier.pitch = false;
  c.phase_classifier.inputs = 48;
  check_against_torch(c, 3, "nopitch", "[phase_classifier]\npitch = false\ninputs = 48\n");
}

// The paper's sizes (T = 100, the minibatch discriminator's 6300 inputs) at batch 4.
TEST(NetworksTorch, PaperSizedNetworksMatchPyTorch) { check_against_torch(config::NetworksConfig{}, 4, "paper"); }

}  // namespace
}  // namespace gesturecl
