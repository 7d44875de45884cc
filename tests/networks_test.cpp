// The six networks of the paper (nn/networks/networks.hpp) at tiny sizes: whole-network gradients
// against central finite differences of the device forward (parameters and input), train and
// inference modes, Keras initialisation, checkpoints (save -> load bit for bit, and every
// refusal), and a 50-step training smoke test per network.
#include <gtest/gtest.h>


#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "nn/checkpoint.hpp"
#include "tests/test_files.hpp"
#include "nn/networks/discriminator_inputs.hpp"
#include "nn/layers/init.hpp"
#include "nn/layers/loss.hpp"
#include "nn/optim/optim.hpp"
#include "io/safetensors.hpp"
#include "config/model_skeleton.hpp"
#include "tests/network_test_util.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl {
namespace {

using namespace testing;

constexpr int kT = 6, kB = 3;

const std::vector<std::string> kNetworks = {"generator",            "phase_classifier",
                                            "phase_discriminator",  "motion_discriminator",
                                            "displacement_discriminator", "minibatch_discriminator"};

NetCase find_case(nn::Networks& nets, const std::string& name, int T = kT, int B = kB) {
  for (NetCase& c : net_cases(nets, T, B))
    if (c.name == name) return c;
  throw std::runtime_error("no network " + name);
}

// n indices spread over [0, size), first and last included.
std::vector<size_t> spread(size_t size, size_t n) {
  std::vector<size_t> out;
  if (size <= n) {
    for (size_t i = 0; i < size; ++i) out.push_back(i);
    return out;
  }
  for (size_t k = 0; k < n; ++k) out.push_back(k * (size - 1) / (n - 1));
  return out;
}

std::string temp_path(const std::string& stem) {
  return (std::filesystem::temp_directory_path() /
          (stem + "_" + std::to_string(::getpid()) + ".safetensors"))
      .string();
}

class NetworkTest : public ::testing::TestWithParam<std::string> {
 protected:
  Context& ctx = test_context();
};

// L = sum(out .* R). The analytic gradients of one backward against central differences of the
// device forward, in training mode (dropout masks are fixed by the key, so the forward is a
// deterministic function), for a spread of elements of every parameter and of the input.
TEST_P(NetworkTest, BackwardMatchesFiniteDifferences) {
  nn::Networks nets(ctx, tiny_config(kT));
  nets.init(7);
  NetCase nc = find_case(nets, GetParam());
  // Keras' zero bias puts the minibatch discriminator's fc_hidden relu exactly on its kink for a
  // row whose input is all zero (fc_in's relu, then dropout, can zero a whole row of a narrow
  // layer), where a central difference sees half the slope and the analytic gradient none. A
  // random bias moves those pre-activations off the kink.
  if (GetParam() == "minibatch_discriminator") {
    nn::Param& b = nets.minibatch_discriminator.fc_hidden.bias;
    b.value.upload(to_float(random_values(b.count(), 40, -0.2, 0.2)));
  }
  const auto x = random_values(size_t(kT) * kB * nc.in_features, 1);
  const auto R = random_values(nc.out_count, 2);
  Buffer<float> xd(ctx, to_float(x)), r(ctx, to_float(R)), dx(ctx, x.size());
  const nn::RngKey key{11, 3, 0};
  const auto loss = [&] {
    nc.forward(xd, true, key);
    const std::vector<float> out = nc.output().download();
    double s = 0;
    for (size_t i = 0; i < nc.out_count; ++i) s += double(out[i]) * R[i];
    return s;
  };
  nn::GradTools(ctx).zero(nc.net->params());
  loss();
  nc.backward(r, &dx);

  // Float forwards: h = 1e-3 keeps the rounding error of the difference (~1e-7 |L| / h) near
  // 1e-4; a larger h (4e-3 was tried) moves a relu's input across its kink for some elements.
  const double h = 1e-3;
  const Tolerance tol{5e-4, 1e-2};
  const auto check = [&](const std::string& what, Buffer<float>& values, const std::vector<float>& analytic,
                         size_t count) {
    std::vector<float> v = values.download();
    std::vector<double> got, fd;
    for (size_t i : spread(count, 6)) {
      const float keep = v[i];
      v[i] = keep + float(h);
      values.upload(v);
      const double up = loss();
      v[i] = keep - float(h);
      values.upload(v);
      const double down = loss();
      v[i] = keep;
      values.upload(v);
      got.push_back(analytic[i]);
      fd.push_back((up - down) / (2 * h));
    }
    EXPECT_TRUE(all_close(what, got, fd, tol));
  };
  check("dx", xd, dx.download(), x.size());
  for (nn::Param* p : nc.net->params()) check(p->name, p->value, p->grad.download(), p->count());
}

// Frozen parameters (nn::FrozenParams, as the generator's step freezes the discriminators and
// the classifier): backward gives the same dx, bit for bit, and leaves every gradient as it was;
// unfrozen again, the same backward adds to them.
TEST_P(NetworkTest, FrozenBackwardGivesTheSameDxAndLeavesGradientsAlone) {
  nn::Networks nets(ctx, tiny_config(kT));
  nets.init(5);
  NetCase nc = find_case(nets, GetParam());
  Buffer<float> x(ctx, to_float(random_values(size_t(kT) * kB * nc.in_features, 8)));
  Buffer<float> r(ctx, to_float(random_values(nc.out_count, 9))), dx(ctx, x.size());
  const nn::RngKey key{4, 1, 0};
  const auto fill_grads = [&](float v) {
    for (nn::Param* p : nc.net->params()) p->grad.upload(std::vector<float>(p->count(), v));
  };
  const auto grads_all = [&](float v) {
    size_t other = 0;
    for (nn::Param* p : nc.net->params())
      for (float g : p->grad.download()) other += g != v;
    return other == 0;
  };
  for (bool train : {true, false}) {
    SCOPED_TRACE(train ? "training mode" : "inference mode");
    fill_grads(0.0f);
    nc.forward(x, train, key);
    nc.backward(r, &dx);
    const std::vector<float> dx_ref = dx.download();
    EXPECT_FALSE(grads_all(0.0f)) << "an unfrozen backward must add to the gradients";
    fill_grads(7.0f);
    {
      const nn::FrozenParams frozen(nc.net->params());
      for (nn::Param* p : nc.net->params()) EXPECT_TRUE(p->frozen) << p->name;
      dx.upload(std::vector<float>(x.size(), -1.0f));
      nc.forward(x, train, key);
      nc.backward(r, &dx);
    }
    EXPECT_EQ(dx.download(), dx_ref) << "freezing changed dx";
    EXPECT_TRUE(grads_all(7.0f)) << "a frozen backward changed a gradient";
    for (nn::Param* p : nc.net->params()) EXPECT_FALSE(p->frozen) << p->name << " stayed frozen";
  }
}

// Inference mode: no dropout (the key changes nothing) and the running statistics of batch
// norm are used and left alone. Training mode: the key changes the dropout masks, and the same
// key repeats them.
TEST_P(NetworkTest, TrainAndInferenceModes) {
  nn::Networks nets(ctx, tiny_config(kT));
  nets.init(3);
  NetCase nc = find_case(nets, GetParam());
  Buffer<float> x(ctx, to_float(random_values(size_t(kT) * kB * nc.in_features, 4)));
  const auto run = [&](bool train, nn::RngKey key) {
    nc.forward(x, train, key);
    std::vector<float> out = nc.output().download();
    out.resize(nc.out_count);
    return out;
  };
  const auto state = [&] {
    std::vector<float> all;
    for (const nn::StateTensor& s : nc.net->state()) {
      const auto v = s.buffer->download();
      all.insert(all.end(), v.begin(), v.end());
    }
    return all;
  };
  const auto state0 = state();
  EXPECT_EQ(run(false, {1, 0, 0}), run(false, {2, 5, 0}));
  EXPECT_EQ(state(), state0) << "inference changed the running statistics";
  const auto a = run(true, {1, 0, 0});
  EXPECT_EQ(a, run(true, {1, 0, 0})) << "the same key must give the same masks";
  EXPECT_NE(a, run(true, {1, 1, 0})) << "another step must give other masks";
  if (!state0.empty()) {
    EXPECT_NE(state(), state0) << "training must move the running statistics";
  }
}

// The generator's warm-up ([model] warmup_frames): a forward over P + T frames with warm-up P
// outputs the last T frames of the plain forward over the same P + T frames, in both modes, and
// its backward from dy (T frames) gives the plain backward's gradients from dy with zeros over
// the first P frames.
TEST(Generator, WarmUpIsTheLastFramesOfOneLongerForward) {
  Context& ctx = test_context();
  const int P = 4, T = kT, B = kB;
  nn::Networks warm(ctx, tiny_config(T)), plain(ctx, tiny_config(T));
  warm.init(11);
  plain.init(11);
  const int S = warm.generator.input_features(), J = warm.generator.output_features();
  const Buffer<float> x(ctx, to_float(random_values(size_t(P + T) * B * S, 12)));
  const std::vector<float> dy = to_float(random_values(size_t(T) * B * J, 13));
  std::vector<float> dy_long(size_t(P) * B * J, 0.0f);
  dy_long.insert(dy_long.end(), dy.begin(), dy.end());
  const Buffer<float> dy_t(ctx, dy), dy_all(ctx, dy_long);
  for (bool train : {false, true}) {
    const nn::RngKey key{5, 2, 0};
    warm.generator.forward(x, T, B, train, key, P);
    plain.generator.forward(x, P + T, B, train, key);
    const std::vector<float> got = warm.generator.output().download();
    std::vector<float> want = plain.generator.output().download();
    want.erase(want.begin(), want.begin() + long(P) * B * J);
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < got.size(); ++i) ASSERT_NEAR(got[i], want[i], 1e-6) << "train " << train << ", value " << i;
    if (!train) continue;
    for (nn::Networks* n : {&warm, &plain})
      for (nn::Param* p : n->generator.params()) p->grad.upload(std::vector<float>(p->count(), 0.0f));
    warm.generator.backward(dy_t, nullptr);
    plain.generator.backward(dy_all, nullptr);
    const std::vector<nn::Param*> pw = warm.generator.params(), pp = plain.generator.params();
    for (size_t k = 0; k < pw.size(); ++k) {
      const std::vector<float> a = pw[k]->grad.download(), b = pp[k]->grad.download();
      double norm = 0;
      for (float v : b) norm = std::max(norm, double(std::fabs(v)));
      EXPECT_GT(norm, 0.0) << pw[k]->name;
      for (size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-5 * (1 + norm)) << pw[k]->name << " " << i;
    }
  }
}

// Save -> load into networks initialised from another seed -> the same outputs, bit for bit,
// in inference mode (which uses the loaded running statistics).
TEST_P(NetworkTest, SaveLoadGivesIdenticalOutputs) {
  const std::string path = temp_path("gesturecl_roundtrip_" + GetParam());
  nn::Networks a(ctx, tiny_config(kT)), b(ctx, tiny_config(kT));
  a.init(1);
  b.init(2);
  NetCase ca = find_case(a, GetParam()), cb = find_case(b, GetParam());
  Buffer<float> x(ctx, to_float(random_values(size_t(kT) * kB * ca.in_features, 5)));
  for (std::uint32_t s = 0; s < 3; ++s) ca.forward(x, true, {9, s, 0});  // move the running stats
  ca.forward(x, false, {});
  const std::vector<float> want = ca.output().download();
  nn::save_checkpoint(path, {ca.net}, checkpoint_info("[model]", "test", 42));
  cb.forward(x, false, {});
  ASSERT_NE(cb.output().download(), want) << "another seed should give other outputs";
  const nn::CheckpointInfo info = nn::load_checkpoint(path, {cb.net});
  cb.forward(x, false, {});
  EXPECT_EQ(cb.output().download(), want);
  EXPECT_EQ(info.stage, "test");
  EXPECT_EQ(info.step, 42);
  EXPECT_EQ(info.config, "[model]");
  EXPECT_EQ(info.networks, std::vector<std::string>{GetParam()});
  std::remove(path.c_str());
}

// A checkpoint is never written with a value that is not finite (a fault, a diverged run): the
// write stops naming the tensor and the element, and the file already there stays as it was.
TEST(Checkpoint, AValueThatIsNotFiniteStopsTheWriteAndKeepsTheFileThere) {
  Context& ctx = test_context();
  const std::string path = temp_path("gesturecl_nonfinite_checkpoint");
  auto read_file = [](const std::string& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  nn::Networks a(ctx, tiny_config(kT));
  a.init(1);
  nn::save_checkpoint(path, {&a.generator}, checkpoint_info("[model]", "test", 1));
  const std::string before = read_file(path);
  nn::Param& p = *a.generator.params()[1];
  std::vector<float> v = p.value.download();
  v[2] = std::numeric_limits<float>::quiet_NaN();
  p.value.upload(v);
  try {
    nn::save_checkpoint(path, {&a.generator}, checkpoint_info("[model]", "test", 2));
    FAIL() << "a NaN was written";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path + ": not written: " + p.name + "[2] is nan"), std::string::npos) << m;
  }
  EXPECT_EQ(read_file(path), before);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::remove(path.c_str());
}

// 50 Adam steps (lr 0.01) on a tiny fixed problem, in training mode (dropout on, at the paper's
// rates), with the hidden layers 16 wide (dropout of 0.5 on 5 units leaves little to learn
// with): the mean loss of the last 5 steps is at most kFactor times the first step's.
// The problems are learnable from the input: the generator's target is a fixed linear map of
// its input, the classifier's label is the largest of the first 4 input features, and the
// discriminators tell inputs in [0, 1) ("real") from inputs in [-1, 0) ("fake"), the minibatch
// one (which sees only similarities) a diverse real batch from a collapsed fake one.
constexpr double kFactor = 0.5;
config::NetworksConfig smoke_config(int T) {
  config::NetworksConfig c = tiny_config(T);
  c.generator.dense = c.generator.gru = 16;
  c.phase_classifier.dense = c.phase_classifier.lstm = c.phase_classifier.bilstm = 16;
  c.phase_discriminator.dense = c.phase_discriminator.bilstm = 16;
  c.motion_discriminator.dense = c.motion_discriminator.lstm = 16;
  c.displacement_discriminator.dense = c.displacement_discriminator.lstm = 16;
  c.minibatch_discriminator.dense = c.minibatch_discriminator.hidden = 16;
  return c;
}
TEST_P(NetworkTest, FiftyTrainingStepsLowerTheLoss) {
  const int T = 8, B = 4;
  nn::Networks nets(ctx, smoke_config(T));
  nets.init(5);
  NetCase nc = find_case(nets, GetParam(), T, B);
  nn::Loss loss(ctx);
  nn::GradTools grads(ctx);
  nn::Adam adam(ctx, nc.net->params(), 1e-2f);
  Buffer<float> value(ctx, 2), dout(ctx, nc.out_count);
  const size_t n_in = size_t(T) * B * nc.in_features;
  const bool discriminator = nc.out_count == size_t(B);
  // Discriminators: "real" inputs around +0.5 against "fake" ones around -0.5. Others: fixed
  // targets (MSE for the generator, labels for the classifier).
  const std::vector<double> x_real = random_values(n_in, 6, 0.0, 1.0);
  Buffer<float> real(ctx, to_float(x_real));
  // The minibatch discriminator sees only how alike a batch's samples are (raw_input false):
  // its fake batch is a collapsed one, every value within 0.05 of -0.5.
  const bool similarities = GetParam() == "minibatch_discriminator";
  Buffer<float> fake(ctx, to_float(random_values(n_in, 7, similarities ? -0.55 : -1.0, similarities ? -0.45 : 0.0)));
  // (A discriminator has one output per sequence, not per frame: no per-frame target, and
  // F_out would be 0; UndefinedBehaviorSanitizer caught the division by it.)
  std::vector<double> y(discriminator ? 0 : nc.out_count);
  const int F_in = nc.in_features, F_out = std::max(1, int(nc.out_count / (size_t(T) * B)));
  for (size_t i = 0; i < y.size(); ++i) {
    const size_t frame = i / F_out, j = i % F_out;
    y[i] = x_real[frame * F_in + j % F_in] - 0.5 * x_real[frame * F_in + (j + 1) % F_in];
  }
  Buffer<float> target(ctx, discriminator ? std::vector<float>{0.0f} : to_float(y));
  std::vector<int> labels(size_t(T) * B);
  // The classifier's labels: the largest of each frame's first four inputs. Only the classifier
  // needs them; for the discriminators AddressSanitizer caught this loop reading past x_real.
  if (GetParam() == "phase_classifier") {
    for (size_t f = 0; f < labels.size(); ++f) {
      labels[f] = 0;
      for (int k = 1; k < std::min(4, F_in); ++k)
        if (x_real[f * F_in + k] > x_real[f * F_in + labels[f]]) labels[f] = k;
    }
  }
  Buffer<int> label_dev(ctx, labels);
  auto& classifier = nets.phase_classifier;
  std::vector<double> history;
  for (std::uint32_t step = 0; step < 50; ++step) {
    grads.zero(nc.net->params());
    const nn::RngKey key{21, step, 0};
    double l = 0;
    if (discriminator) {
      for (int side = 0; side < 2; ++side) {
        nc.forward(side == 0 ? real : fake, true, key);
        loss.bce_logits(value, 0, dout, nc.output(), B, side == 0 ? 1.0f : 0.0f, nullptr, {0.5f, false});
        nc.backward(dout, nullptr);
        l += 0.5 * value.download()[0];
      }
    } else if (GetParam() == "phase_classifier") {
      classifier.forward(real, T, B, true, key);
      loss.softmax_xent(value, 0, dout, classifier.logits(), label_dev, T * B, classifier.classes());
      classifier.backward_logits(dout, nullptr);
      l = value.download()[0];
    } else {
      nc.forward(real, true, key);
      loss.mse(value, 0, dout, nc.output(), target, int(nc.out_count));
      nc.backward(dout, nullptr);
      l = value.download()[0];
    }
    history.push_back(l);
    adam.step();
  }
  double last = 0;
  for (int i = 45; i < 50; ++i) last += history[i] / 5;
  EXPECT_LT(last, kFactor * history[0]) << GetParam() << ": loss " << history[0] << " -> " << last;
  std::cout << GetParam() << ": loss " << history[0] << " -> " << last << " (mean of the last 5 steps)\n";
}

INSTANTIATE_TEST_SUITE_P(Networks, NetworkTest, ::testing::ValuesIn(kNetworks),
                         [](const auto& info) { return info.param; });

// ---- the generator's adversarial gradient through each discriminator -------------------------

// x (speech) -> generator -> y -> the discriminator's input (nn/networks/discriminator_inputs.hpp) ->
// discriminator -> logits; for the phase discriminator through the frozen phase classifier (in
// inference mode) and the offsets. L = sum(logits .* R); the generator's parameter gradients
// against central differences of the whole chain.
class AdversarialChain : public ::testing::TestWithParam<std::string> {};

TEST_P(AdversarialChain, GeneratorGradientMatchesFiniteDifferences) {
  Context& ctx = test_context();
  config::NetworksConfig config = tiny_config(kT);
  // "phase_discriminator_without_pitch": the classifier of Table 3, offsets only.
  const bool pitch = GetParam() != "phase_discriminator_without_pitch";
  const std::string which = pitch ? GetParam() : "phase_discriminator";
  config.generator.joints = config::kModelJoints;
  config.phase_classifier.pitch = pitch;
  config.phase_classifier.inputs = 3 * config::kArmJoints + (pitch ? 1 : 0);
  config.motion_discriminator.inputs = 3 * config::kModelJoints + config.generator.speech_features;
  config.displacement_discriminator.inputs = 3 * config::kArmJoints;
  config.minibatch_discriminator.features = 3 * config::kModelJoints;
  // Per frame, eq. 2's |M_i - M_j| kinks are T times as many and central differences of h 1e-3
  // cross one (measured: one element off by 8 %, converging as h shrinks); the per-frame chain is
  // checked exactly against PyTorch's autograd (tests/train_torch_test.cpp), and here the
  // flattened window's.
  config.minibatch_discriminator.input = config::MinibatchDiscriminatorConfig::Input::Window;
  nn::Networks nets(ctx, config);
  nets.init(9);
  auto& g = nets.generator;
  auto& cls = nets.phase_classifier;
  const int S = g.input_features(), J = g.output_features(), C = cls.classes(), R = kT * kB;
  nn::DiscriminatorInputs inputs(ctx, config::arm_joint_columns(), J, S, pitch);
  ASSERT_EQ(inputs.classifier_features(), cls.input_features());
  nn::Discriminator* d = which == "phase_discriminator" ? (nn::Discriminator*)&nets.phase_discriminator
                         : which == "motion_discriminator" ? (nn::Discriminator*)&nets.motion_discriminator
                         : which == "displacement_discriminator" ? (nn::Discriminator*)&nets.displacement_discriminator
                                                                   : (nn::Discriminator*)&nets.minibatch_discriminator;
  Buffer<float> speech(ctx, to_float(random_values(size_t(R) * S, 1)));
  const auto Rw = random_values(kB, 2);
  Buffer<float> r(ctx, to_float(Rw));
  Buffer<float> d_in(ctx, size_t(R) * d->input_features()), dd_in(ctx, d_in.size());
  Buffer<float> c_in(ctx, size_t(R) * cls.input_features()), dc_in(ctx, c_in.size());
  Buffer<float> dprob(ctx, size_t(R) * C), dy(ctx, size_t(R) * J);
  const nn::RngKey key{4, 1, 0};
  const auto loss = [&] {
    g.forward(speech, kT, kB, true, key);
    const Buffer<float>& y = g.output();
    const Buffer<float>* x = &d_in;
    if (which == "phase_discriminator") {
      inputs.classifier(c_in, y, speech, kT, kB);
      cls.forward(c_in, kT, kB, false);
      inputs.phase(d_in, cls.probabilities(), C, speech, kT, kB);
    } else if (which == "motion_discriminator") {
      inputs.motion(d_in, y, speech, kT, kB);
    } else if (which == "displacement_discriminator") {
      inputs.displacement(d_in, y, kT, kB);
    } else {
      x = &y;
    }
    d->forward(*x, kT, kB, true, key);
    const auto logits = d->logits().download();
    double s = 0;
    for (int b = 0; b < kB; ++b) s += double(logits[b]) * Rw[b];
    return s;
  };
  nn::GradTools(ctx).zero(g.params());
  loss();
  nn::TensorOps(ctx).fill(dy, R * J, 0.0f);
  if (which == "minibatch_discriminator") {
    d->backward(r, &dy);
  } else {
    d->backward(r, &dd_in);
    if (which == "phase_discriminator") {
      inputs.phase_backward(dprob, dd_in, C, kT, kB);
      cls.backward_probabilities(dprob, &dc_in);
      inputs.classifier_backward(dy, dc_in, kT, kB);
    } else if (which == "motion_discriminator") {
      inputs.motion_backward(dy, dd_in, kT, kB);
    } else {
      inputs.displacement_backward(dy, dd_in, kT, kB);
    }
  }
  g.backward(dy, nullptr);

  const double h = 1e-3;
  const Tolerance tol{5e-4, 1e-2};
  for (nn::Param* p : g.params()) {
    const std::vector<float> analytic = p->grad.download();
    std::vector<float> v = p->value.download();
    std::vector<double> got, fd;
    for (size_t i : spread(p->count(), 4)) {
      const float keep = v[i];
      v[i] = keep + float(h);
      p->value.upload(v);
      const double up = loss();
      v[i] = keep - float(h);
      p->value.upload(v);
      const double down = loss();
      v[i] = keep;
      p->value.upload(v);
      got.push_back(analytic[i]);
      fd.push_back((up - down) / (2 * h));
    }
    EXPECT_TRUE(all_close(p->name, got, fd, tol));
  }
  // The gradient reached the generator: not all zero.
  double norm = 0;
  for (float v : g.fc_in.weight.grad.download()) norm += double(v) * v;
  EXPECT_GT(norm, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Discriminators, AdversarialChain,
                         ::testing::Values("phase_discriminator", "phase_discriminator_without_pitch",
                                           "motion_discriminator", "displacement_discriminator",
                                           "minibatch_discriminator"),
                         [](const auto& info) { return std::string(info.param); });

// ---- Keras initialisation ------------------------------------------------------------------

TEST(NetworkInit, KerasDefaults) {
  Context& ctx = test_context();
  config::NetworksConfig config = tiny_config();
  nn::Networks nets(ctx, config);
  nets.init(17);
  // Glorot uniform: inside the limit, variance near limit^2 / 3 (a 27 x 256 matrix).
  const auto w = nn::glorot_uniform(17, "x", 27, 256, 27 * 256);
  const double limit = std::sqrt(6.0 / (27 + 256));
  double var = 0;
  for (float v : w) {
    EXPECT_LE(std::abs(v), limit);
    var += double(v) * v / w.size();
  }
  EXPECT_NEAR(var, limit * limit / 3, 0.05 * limit * limit / 3);
  // Orthogonal recurrent weights: W^T W = I for (G*H, H).
  auto& hh = nets.generator.gru.weight_hh;
  const auto q = hh.value.download();
  const int rows = hh.shape[0], cols = hh.shape[1];
  for (int i = 0; i < cols; ++i)
    for (int j = 0; j < cols; ++j) {
      double s = 0;
      for (int r = 0; r < rows; ++r) s += double(q[r * cols + i]) * q[r * cols + j];
      EXPECT_NEAR(s, i == j ? 1.0 : 0.0, 1e-5) << i << "," << j;
    }
  // The LSTM's forget-gate bias is 1 (in bias_ih; bias_hh stays 0), the others 0.
  auto& lstm = nets.motion_discriminator.lstm;
  const int H = lstm.hidden_size();
  const auto b = lstm.bias_ih.value.download();
  for (int i = 0; i < 4 * H; ++i) EXPECT_EQ(b[i], (i >= H && i < 2 * H) ? 1.0f : 0.0f) << i;
  for (float v : lstm.bias_hh.value.download()) EXPECT_EQ(v, 0.0f);
  for (float v : nets.generator.fc_in.bias.value.download()) EXPECT_EQ(v, 0.0f);
  for (float v : nets.generator.bn.weight.value.download()) EXPECT_EQ(v, 1.0f);
  for (float v : nets.generator.bn.running_var.download()) EXPECT_EQ(v, 1.0f);
}

TEST(NetworkInit, SameSeedSameValuesWhateverElseIsBuilt) {
  Context& ctx = test_context();
  const config::NetworksConfig config = tiny_config();
  nn::Networks all(ctx, config);
  all.init(5);
  nn::Generator alone(ctx, config.generator);
  alone.init(5);
  const auto p_all = all.generator.params(), p_alone = alone.params();
  for (size_t i = 0; i < p_all.size(); ++i) {
    EXPECT_EQ(p_all[i]->value.download(), p_alone[i]->value.download()) << p_all[i]->name;
  }
  alone.init(6);
  EXPECT_NE(all.generator.gru.weight_ih.value.download(), alone.gru.weight_ih.value.download());
  // The two directions of a BiLSTM differ (their names differ).
  EXPECT_NE(all.phase_classifier.bilstm.forward_direction().weight_hh.value.download(),
            all.phase_classifier.bilstm.reverse_direction().weight_hh.value.download());
}

// The parameter count from the shapes alone (checked against the device before anything is
// built) is the count of the built networks, for the paper's sizes and for odd ones.
TEST(Networks, PlannedParameterCountIsTheBuiltOne) {
  Context& ctx = test_context();
  config::NetworksConfig odd;
  odd.frames = 7;
  odd.generator.dense = 9;
  odd.generator.gru = 5;
  odd.phase_classifier.dense = 3;
  odd.phase_classifier.lstm = 6;
  odd.phase_classifier.bilstm = 4;
  odd.phase_classifier.classes = 6;
  odd.phase_discriminator.dense = 11;
  odd.phase_discriminator.bilstm = 2;
  odd.motion_discriminator.dense = 8;
  odd.motion_discriminator.lstm = 3;
  odd.displacement_discriminator.dense = 5;
  odd.displacement_discriminator.lstm = 7;
  odd.minibatch_discriminator.kernels = 4;
  odd.minibatch_discriminator.dims = 3;
  odd.minibatch_discriminator.dense = 10;
  odd.minibatch_discriminator.hidden = 6;
  config::NetworksConfig window = odd;  // the minibatch discriminator on flattened windows, raw frames beside
  window.minibatch_discriminator.input = config::MinibatchDiscriminatorConfig::Input::Window;
  window.minibatch_discriminator.raw_input = true;
  for (const config::NetworksConfig& config : {config::NetworksConfig{}, odd, window}) {
    nn::Networks nets(ctx, config);
    std::size_t built = 0;
    for (nn::Network* n : nets.all()) built += n->parameter_count();
    EXPECT_EQ(nn::planned_parameter_count(config), built);
  }
}

TEST(Networks, ConfigsTooLargeForTheDeviceAreRefusedBeforeAnythingIsBuilt) {
  Context& ctx = test_context();
  config::NetworksConfig huge;
  huge.phase_classifier.lstm = huge.phase_classifier.bilstm = 4096;
  huge.phase_discriminator.bilstm = huge.motion_discriminator.lstm = huge.displacement_discriminator.lstm = 4096;
  huge.minibatch_discriminator.kernels = 4096;
  huge.minibatch_discriminator.dims = 40;
  huge.minibatch_discriminator.input = config::MinibatchDiscriminatorConfig::Input::Window;  // 6300 x 4096 x 40
  const std::uint64_t need = nn::planned_parameter_count(huge) * 16;
  ASSERT_GT(need, ctx.device().global_mem_bytes / 2) << "the test's config fits this device; make it larger";
  const std::uint64_t before = ctx.allocated_bytes();
  testing::expect_refusal<BackendError>([&] { nn::Networks nets(ctx, huge); },
                                        {"million parameters", "of device memory", ctx.device().device_name});
  EXPECT_EQ(ctx.allocated_bytes(), before);
}

TEST(Networks, PaperSizes) {
  Context& ctx = test_context();
  config::NetworksConfig config;
  nn::Networks nets(ctx, config);
  EXPECT_EQ(nets.generator.input_features(), 27);
  EXPECT_EQ(nets.generator.output_features(), 63);
  EXPECT_EQ(nets.phase_classifier.input_features(), 49);
  EXPECT_EQ(nets.phase_discriminator.input_features(), 5);  // 4 classes + F0
  EXPECT_EQ(nets.motion_discriminator.input_features(), 90);
  EXPECT_EQ(nets.displacement_discriminator.input_features(), 48);
  // The defaults: eq. 2 per frame (63 values), the similarities alone into the input layer.
  EXPECT_EQ(nets.minibatch_discriminator.minibatch.weight.shape, (std::vector<int>{63, 300, 5}));
  // Figure 6 b's caption: minibatch layer -> input transformation -> dropout -> another
  // feed-forward transformation -> sigmoid output.
  std::vector<std::string> names;
  for (nn::Param* p : nets.minibatch_discriminator.params()) names.push_back(p->name);
  EXPECT_EQ(names, (std::vector<std::string>{
                       "minibatch_discriminator.minibatch.weight", "minibatch_discriminator.fc_in.weight",
                       "minibatch_discriminator.fc_in.bias", "minibatch_discriminator.fc_hidden.weight",
                       "minibatch_discriminator.fc_hidden.bias", "minibatch_discriminator.fc_out.weight",
                       "minibatch_discriminator.fc_out.bias"}));
  EXPECT_EQ(nets.minibatch_discriminator.fc_in.weight.shape, (std::vector<int>{256, 300}));
  EXPECT_EQ(nets.minibatch_discriminator.fc_hidden.weight.shape, (std::vector<int>{256, 256}));
  EXPECT_EQ(nets.minibatch_discriminator.parameter_count(),
            size_t(63 * 300 * 5 + (300 * 256 + 256) + (256 * 256 + 256) + 257));
  // Our first reading of the paper: a window's 100 frames flattened (6300 values), beside its
  // similarities into the input layer.
  config::NetworksConfig window = config;
  window.minibatch_discriminator.input = config::MinibatchDiscriminatorConfig::Input::Window;
  window.minibatch_discriminator.raw_input = true;
  nn::MinibatchDiscriminator flat(ctx, window.minibatch_discriminator, window.frames);
  EXPECT_EQ(flat.minibatch.weight.shape, (std::vector<int>{6300, 300, 5}));
  EXPECT_EQ(flat.fc_in.weight.shape, (std::vector<int>{256, 6300 + 300}));
  EXPECT_EQ(flat.parameter_count(), size_t(6300 * 300 * 5 + (6600 * 256 + 256) + (256 * 256 + 256) + 257));
  // Dense 27x256 + BN 2x256 + GRU 3x256x(256+256) + 2x3x256 + Dense 256x63 + 63.
  EXPECT_EQ(nets.generator.parameter_count(),
            size_t(27 * 256 + 256 + 2 * 256 + 3 * 256 * 512 + 2 * 3 * 256 + 256 * 63 + 63));
  nets.generator.set_stage(true);
  EXPECT_FLOAT_EQ(nets.generator.drop.p, 0.2f);
  EXPECT_FLOAT_EQ(nets.generator.gru.dropout.input, 0.2f);
  nets.generator.set_stage(false);
  EXPECT_FLOAT_EQ(nets.generator.drop.p, 0.3f);
  EXPECT_FLOAT_EQ(nets.generator.gru.dropout.input, 0.5f);
  EXPECT_FLOAT_EQ(nets.phase_discriminator.bilstm.forward_direction().dropout.recurrent, 0.3f);
  EXPECT_FLOAT_EQ(nets.motion_discriminator.lstm.dropout.recurrent, 0.1f);
}

// [phase_classifier] pitch (Table 3): without pitch the classifier takes the 48 offsets alone,
// and its input is exactly the with-pitch input less the F0 column.
TEST(Networks, ClassifierInputWithAndWithoutPitch) {
  Context& ctx = test_context();
  const int T = 4, B = 3, J = 3 * config::kModelJoints, S = 27, R = T * B;
  nn::DiscriminatorInputs with(ctx, config::arm_joint_columns(), J, S, true);
  nn::DiscriminatorInputs without(ctx, config::arm_joint_columns(), J, S, false);
  ASSERT_EQ(with.classifier_features(), 49);
  ASSERT_EQ(without.classifier_features(), 48);
  Buffer<float> y(ctx, to_float(random_values(size_t(R) * J, 3)));
  const std::vector<float> sv = to_float(random_values(size_t(R) * S, 4));
  Buffer<float> s(ctx, sv);
  Buffer<float> a(ctx, size_t(R) * 49), b(ctx, size_t(R) * 48);
  with.classifier(a, y, s, T, B);
  without.classifier(b, y, s, T, B);
  const auto av = a.download(), bv = b.download();
  for (int r = 0; r < R; ++r) {
    for (int k = 0; k < 48; ++k) ASSERT_EQ(bv[size_t(r) * 48 + k], av[size_t(r) * 49 + k]) << r << "," << k;
    EXPECT_EQ(av[size_t(r) * 49 + 48], sv[size_t(r) * S + S - 1]) << "F0 last, row " << r;
  }
  config::NetworksConfig config;
  config.phase_classifier.pitch = false;
  config.phase_classifier.inputs = 48;
  nn::PhaseClassifier cls(ctx, config.phase_classifier);
  EXPECT_EQ(cls.input_features(), 48);
  EXPECT_EQ(cls.fc_in.weight.shape, (std::vector<int>{128, 48}));
}

// ---- checkpoint refusals ---------------------------------------------------------------------

class CheckpointRefusal : public ::testing::Test {
 protected:
  void SetUp() override {
    nets.init(1);
    nn::save_checkpoint(path, {&nets.generator, &nets.phase_classifier}, checkpoint_info("cfg", "s", 1));
    other.init(2);
    before = snapshot();
  }
  void TearDown() override { std::remove(path.c_str()); }
  std::vector<std::vector<float>> snapshot() {
    std::vector<std::vector<float>> all;
    for (nn::Network* n : {(nn::Network*)&other.generator, (nn::Network*)&other.phase_classifier})
      for (nn::Param* p : n->params()) all.push_back(p->value.download());
    return all;
  }
  // Loading fails with a message naming the file and containing `problem`; nothing changed.
  void expect_refused(const std::string& problem) {
    try {
      nn::load_checkpoint(path, {&other.generator, &other.phase_classifier});
      ADD_FAILURE() << "loaded a bad checkpoint (" << problem << ")";
    } catch (const nn::CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
    }
    EXPECT_EQ(snapshot(), before) << "a refused checkpoint changed a network";
  }
  void rewrite(const std::function<void(io::TensorFile&)>& change) {
    io::TensorFile f = io::read_safetensors(path);
    change(f);
    io::write_safetensors(path, f);
  }
  Context& ctx = test_context();
  const std::string path = temp_path("gesturecl_refusal");
  nn::Networks nets{ctx, tiny_config()}, other{ctx, tiny_config()};
  std::vector<std::vector<float>> before;
};

TEST_F(CheckpointRefusal, TruncatedFile) {
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size / 2);
  expect_refused("not a valid safetensors file");
}

TEST_F(CheckpointRefusal, MissingTensor) {
  // The missing tensor is in the second network, so the first one would be loaded by a reader
  // that loads as it checks.
  rewrite([](io::TensorFile& f) { f.tensors.erase("phase_classifier.fc_out.bias"); });
  expect_refused("missing tensor 'phase_classifier.fc_out.bias'");
}

TEST_F(CheckpointRefusal, WrongShape) {
  rewrite([](io::TensorFile& f) {
    io::Tensor& t = f.tensors.at("phase_classifier.bilstm.weight_hh_l0_reverse");
    t.shape = {t.shape[1], t.shape[0]};
  });
  expect_refused("has shape (4, 16), the network needs (16, 4)");
}

TEST_F(CheckpointRefusal, UnexpectedTensor) {
  rewrite([](io::TensorFile& f) { f.tensors["phase_classifier.extra.weight"] = {{1}, {0.0}, "F32"}; });
  expect_refused("'phase_classifier.extra.weight' is not part of phase_classifier");
}

TEST_F(CheckpointRefusal, UnknownFormatVersion) {
  rewrite([](io::TensorFile& f) { f.metadata["format_version"] = "3"; });
  expect_refused("unknown format version '3'");
}

// A version-1 file (before the minibatch discriminator's second feed-forward layer): its other
// networks, unchanged since, still load; its minibatch discriminator is refused with the reason.
TEST_F(CheckpointRefusal, VersionOneLoadsAllButTheMinibatchDiscriminator) {
  nn::save_checkpoint(path, nets.all(), checkpoint_info("cfg", "s", 1));
  rewrite([](io::TensorFile& f) { f.metadata["format_version"] = "1"; });
  EXPECT_EQ(nn::read_checkpoint_info(path).format_version, 1);
  nn::load_checkpoint(path, {&other.generator});
  EXPECT_EQ(other.generator.gru.weight_hh.value.download(), nets.generator.gru.weight_hh.value.download());
  before = snapshot();
  try {
    nn::load_checkpoint(path, {&other.phase_classifier, &other.minibatch_discriminator});
    ADD_FAILURE() << "loaded a version-1 minibatch discriminator";
  } catch (const nn::CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("format version 1 holds a minibatch discriminator without the second "
                                         "feed-forward layer"), std::string::npos) << e.what();
  }
  EXPECT_EQ(snapshot(), before) << "a refused checkpoint changed a network";
}

TEST_F(CheckpointRefusal, NotAGestureclFile) {
  rewrite([](io::TensorFile& f) { f.metadata.clear(); });
  expect_refused("not a gesturecl checkpoint");
}

TEST_F(CheckpointRefusal, NetworkNotInTheFile) {
  try {
    nn::load_checkpoint(path, {&other.motion_discriminator});
    ADD_FAILURE() << "loaded a network the file does not hold";
  } catch (const nn::CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("holds no motion_discriminator (it holds: generator, phase_classifier)"),
              std::string::npos) << e.what();
  }
}

TEST_F(CheckpointRefusal, OtherNetworksOfTheFileAreIgnored) {
  nn::load_checkpoint(path, {&other.generator});
  EXPECT_EQ(other.generator.gru.weight_hh.value.download(), nets.generator.gru.weight_hh.value.download());
}

}  // namespace
}  // namespace gesturecl
