// Every training step of train/steps.hpp against the PyTorch twin (scripts/gesturecl_torch.py
// steps): the classifier step, the MSE step, the four discriminator steps, eq. 3's generator
// step through the frozen classifier and all four discriminators, and the objective step (MSE +
// continuity + fingers on de-normalised positions). Each runs from the same checkpoint and
// batch with every dropout rate 0 (the twin has no Keras-style recurrent dropout), under an
// optimizer that records each parameter's gradient at every update and then applies plain SGD,
// so that a discriminator step's second (generated) half sees the first half's update exactly
// as the twin does. The twin recomputes each step in float64 with autograd and compares every
// recorded gradient and every loss. The optimizers' own arithmetic (Adam, RMSprop) has its
// tests in tests/optim_test.cpp. Skipped, with the reason, where python3-torch is missing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <sstream>

#include "config/model_skeleton.hpp"
#include "nn/checkpoint.hpp"
#include "io/safetensors.hpp"
#include "tests/network_test_util.hpp"
#include "tests/recording_sgd.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/test_files.hpp"
#include "train/steps.hpp"

namespace gesturecl {
namespace {

using namespace testing;

// Small networks with the model's joints and speech features, every dropout rate 0.
const char* kConfig = R"(
[model]
frames = 12
[generator]
dense = 16
gru = 12
dropout_pretrain = 0.0
dropout_adversarial = 0.0
gru_dropout_pretrain = 0.0
gru_dropout_adversarial = 0.0
[phase_classifier]
dense = 10
lstm = 8
bilstm = 6
dropout = 0.0
[phase_discriminator]
dense = 8
bilstm = 5
dropout = 0.0
rnn_dropout = 0.0
rnn_recurrent_dropout = 0.0
[motion_discriminator]
dense = 8
lstm = 6
dropout = 0.0
rnn_dropout = 0.0
rnn_recurrent_dropout = 0.0
[displacement_discriminator]
dense = 8
lstm = 6
dropout = 0.0
rnn_dropout = 0.0
rnn_recurrent_dropout = 0.0
[minibatch_discriminator]
kernels = 7
dims = 3
dense = 9
hidden = 5
dropout = 0.0
[train.adversarial]
mse_weight = 0.7
continuity_weight = 1.3
finger_weight = 0.4
)";

constexpr float kLr = 0.05f;

// Records every parameter's gradient at each step() as "<tag>.<call>.<param>" (a Param's name
// is "<network>.<layer>.<tensor>"), then p -= lr g.
testing::RecordingSgd recording_sgd(nn::Network& net, const std::string& tag, io::TensorFile& out) {
  return testing::RecordingSgd(net.params(), kLr, [&out, tag](int call, const nn::Param& p, const std::vector<float>& g) {
    out.tensors[tag + "." + std::to_string(call) + "." + p.name] = {{long(g.size())}, to_double(g), "F32"};
  });
}

// The choices of [minibatch_discriminator] and the smoothness terms that are not the paper's,
// set back to the paper's reading (the defaults are chosen by measurement, docs/training.md).
const char* kPaperChoices = R"(
[minibatch_discriminator]
input = "window"
raw_input = true
[train.pretrain]
velocity_weight = 0.0
[train.adversarial]
velocity_weight = 0.0
)";

// kConfig with `choices` merged in (a table given in both: choices' keys appended to kConfig's).
std::string with_choices(const std::string& choices) {
  std::string text = kConfig;
  std::string table;
  std::istringstream in(choices);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    if (line.front() == '[') {
      table = line;
      if (text.find(table + "\n") == std::string::npos) text += table + "\n";
      continue;
    }
    const size_t at = text.find(table + "\n") + table.size() + 1;
    text.insert(at, line + "\n");
  }
  return text;
}

void every_step_against_torch(const std::string& config_text) {
  Context& ctx = test_context();
  const config::Config config = config::parse_config(config_text, "train_torch_test.toml");
  const int T = config.networks.frames, B = 4, S = 27, J = 63;
  const int C = config.networks.phase_classifier.classes;
  ScratchDir dir("gesturecl_steps_torch");

  // The batch: speech with a positive F0 column, motion, labels with unannotated frames.
  io::TensorFile batch;
  std::vector<double> speech = random_values(size_t(T) * B * S, 41, -1.0, 1.0);
  for (size_t r = 0; r < size_t(T) * B; ++r) speech[r * S + S - 1] = 0.5 + 0.5 * speech[r * S + S - 1];
  const std::vector<double> motion = random_values(size_t(T) * B * J, 42, -1.0, 1.0);
  const std::vector<double> u = random_values(size_t(T) * B, 43, 0.0, 1.0);
  std::vector<int> labels(u.size());
  std::vector<double> labels_d(u.size());
  for (size_t i = 0; i < u.size(); ++i) labels_d[i] = labels[i] = u[i] < 0.2 ? -1 : int(u[i] * 10) % C;
  data::Normalisation norm;
  norm.motion_std = to_float(random_values(size_t(J), 44, 0.5, 3.0));
  train::DeviceBatch b(ctx);
  b.T = T;
  b.B = B;
  b.speech = Buffer<float>(ctx, to_float(speech));
  b.motion = Buffer<float>(ctx, to_float(motion));
  b.labels = Buffer<int>(ctx, labels);
  batch.tensors["speech"] = {{T, B, S}, speech, "F32"};
  batch.tensors["motion"] = {{T, B, J}, motion, "F32"};
  batch.tensors["labels"] = {{T, B}, labels_d, "F32"};
  batch.tensors["motion_std"] = {{J}, to_double(norm.motion_std), "F32"};
  std::vector<double> cols, pairs;
  for (int c : config::arm_joint_columns()) cols.push_back(c);
  for (int p : config.skeleton.finger_pairs) pairs.push_back(p);
  batch.tensors["arm_columns"] = {{long(cols.size())}, cols, "F32"};
  batch.tensors["finger_pairs"] = {{long(pairs.size())}, pairs, "F32"};
  const auto weights = train::adversarial_weights(config.train.adversarial, {true, true, true, true});
  batch.tensors["weights"] = {{4}, to_double(std::vector<float>(weights.begin(), weights.end())), "F32"};
  batch.metadata["lr"] = std::to_string(kLr);
  batch.metadata["mse_weight"] = std::to_string(config.train.adversarial.mse_weight);
  batch.metadata["continuity_weight"] = std::to_string(config.train.adversarial.continuity_weight);
  batch.metadata["finger_weight"] = std::to_string(config.train.adversarial.finger_weight);
  batch.metadata["velocity_weight"] = std::to_string(config.train.adversarial.velocity_weight);
  batch.metadata["pretrain_velocity_weight"] = std::to_string(config.train.pretrain.velocity_weight);

  // The starting point: initialised networks whose batch-norm statistics have moved.
  const std::string before = dir.file("before.safetensors");
  {
    nn::Networks nets(ctx, config.networks);
    nets.init(5);
    train::Steps steps(ctx, nets, config, norm);
    for (std::uint32_t s = 0; s < 3; ++s) {
      steps.generate(nets.generator, b, {9, s, 0}, true);
      steps.classify(b.motion, b);
      io::TensorFile unused;
      auto no_update = recording_sgd(nets.phase_classifier, "warm", unused);
      no_update.lr = 0.0f;
      steps.classifier_step(no_update, b, {9, s, 0}, nullptr);  // the classifier's statistics
    }
    nn::save_checkpoint(before, nets.all(), checkpoint_info(config_text, "test", 0));
  }

  io::TensorFile ours;
  const auto run = [&](const std::string& tag, const std::function<void(nn::Networks&, train::Steps&)>& step) {
    nn::Networks nets(ctx, config.networks);
    nn::load_checkpoint(before, nets.all());
    train::Steps steps(ctx, nets, config, norm);
    step(nets, steps);
    const std::vector<float> v = steps.read_values();
    ours.tensors[tag + ".values"] = {{long(v.size())}, to_double(v), "F32"};
  };
  const nn::RngKey key{3, 1, 0};
  run("classifier", [&](nn::Networks& n, train::Steps& s) {
    auto opt = recording_sgd(n.phase_classifier, "classifier", ours);
    s.classifier_step(opt, b, key, nullptr);
  });
  run("mse", [&](nn::Networks& n, train::Steps& s) {
    auto opt = recording_sgd(n.generator, "mse", ours);
    s.mse_step(n.generator, opt, b, key);
  });
  for (int a = 0; a < train::kAdversaries; ++a) {
    const auto adv = static_cast<train::Adversary>(a);
    const std::string tag = std::string("disc_") + train::adversary_name(adv);
    run(tag, [&](nn::Networks& n, train::Steps& s) {
      auto opt = recording_sgd(s.discriminator(adv), tag, ours);
      s.generate(n.generator, b, key, true);
      s.discriminator_step(adv, opt, b, key);
    });
  }
  run("generator", [&](nn::Networks& n, train::Steps& s) {
    auto opt = recording_sgd(n.generator, "generator", ours);
    s.generate(n.generator, b, key, true);
    s.generator_step(n.generator, opt, b, weights, key);
  });
  run("objective", [&](nn::Networks& n, train::Steps& s) {
    auto opt = recording_sgd(n.generator, "objective", ours);
    s.objective_step(n.generator, opt, b, key);
  });
  io::write_safetensors(dir.file("batch.safetensors"), batch);
  io::write_safetensors(dir.file("ours.safetensors"), ours);
  // float32 on the device against float64 in PyTorch through 12 recurrent steps and a
  // classifier inside the generator's gradient: 1e-6 + 1e-4 |torch| (3.2e-7 the largest measured).
  const std::string cmd = std::string("/usr/bin/python3 ") + GESTURECL_SOURCE_DIR + "/scripts/gesturecl_torch.py steps " +
                          before + " " + dir.file("batch.safetensors") + " " + dir.file("ours.safetensors") +
                          " --abs 1e-6 --rel 1e-4";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

bool have_torch() { return std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") == 0; }
#define SKIP_WITHOUT_TORCH()                                                                       \
  if (!have_torch())                                                                               \
  GTEST_SKIP() << "python3-torch is not installed for /usr/bin/python3 (scripts/install-deps.sh installs it)"

// The built-in defaults: the per-frame minibatch discriminator on the similarities alone, the
// velocity terms of pretraining and of the objective step.
TEST(StepsTorch, EveryTrainingStepMatchesPyTorch) {
  SKIP_WITHOUT_TORCH();
  every_step_against_torch(kConfig);
}

// The paper's reading: the flattened window beside its similarities, no velocity terms.
TEST(StepsTorch, EveryTrainingStepMatchesPyTorchWithThePapersChoices) {
  SKIP_WITHOUT_TORCH();
  every_step_against_torch(with_choices(kPaperChoices));
}

}  // namespace
}  // namespace gesturecl
