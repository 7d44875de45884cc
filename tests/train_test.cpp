// The training schedule (train/): the logic with scripted inputs — the §6.1 history rule, eq. 3's
// renormalised weights, the classifier's F1, the batch order — and short real runs of the whole
// schedule on a generated corpus at tiny sizes: the losses fall where they must, nothing
// diverges, the frozen classifier stays bit-identical through adversarial training, the fresh
// discriminators start from their initialisation, and the same inputs give the same bits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "nn/checkpoint.hpp"
#include "io/safetensors.hpp"
#include "data/synth/synth_corpus.hpp"
#include "tests/test_context.hpp"
#include "tests/test_files.hpp"
#include "eval/evaluate.hpp"
#include "eval/held_out.hpp"
#include "train/schedule.hpp"

namespace gesturecl {
namespace {

namespace fs = std::filesystem;

TEST(HistoryRule, UpgradesAfterThreeBatchesInARowAndEndsAfterTheLast) {
  train::HistoryRule rule(3, 0.7, 3);
  // Two good batches, a bad one: the streak restarts.
  for (double a : {0.8, 0.9, 0.5, 0.7, 0.75}) EXPECT_FALSE(rule.update(a)) << a;
  EXPECT_EQ(rule.index(), 0);
  EXPECT_EQ(rule.streak(), 2);
  EXPECT_TRUE(rule.update(0.71));  // three in a row at >= 0.7 (0.7 counts)
  EXPECT_EQ(rule.index(), 1);
  EXPECT_EQ(rule.streak(), 0);
  for (int k = 0; k < 2; ++k) EXPECT_FALSE(rule.update(0.99));
  EXPECT_TRUE(rule.update(0.99));
  EXPECT_EQ(rule.index(), 2);  // the last snapshot
  EXPECT_FALSE(rule.done());
  for (int k = 0; k < 2; ++k) EXPECT_FALSE(rule.update(1.0));
  EXPECT_TRUE(rule.update(1.0));
  EXPECT_TRUE(rule.done()) << "the last snapshot passed";
  EXPECT_EQ(rule.index(), 2);
  EXPECT_FALSE(rule.update(1.0)) << "nothing after done";
}

TEST(AdversarialWeights, PapersRatioAndRenormalisedAblations) {
  const config::AdversarialConfig c;  // 2:4:4:1
  const auto all = train::adversarial_weights(c, {true, true, true, true});
  EXPECT_FLOAT_EQ(all[0], 2.0f / 11);
  EXPECT_FLOAT_EQ(all[1], 4.0f / 11);
  EXPECT_FLOAT_EQ(all[2], 4.0f / 11);
  EXPECT_FLOAT_EQ(all[3], 1.0f / 11);
  // Without the minibatch discriminator: 2:4:0:1 over 7.
  const auto no_mb = train::adversarial_weights(c, {true, true, false, true});
  EXPECT_FLOAT_EQ(no_mb[0], 2.0f / 7);
  EXPECT_FLOAT_EQ(no_mb[1], 4.0f / 7);
  EXPECT_EQ(no_mb[2], 0.0f);
  EXPECT_FLOAT_EQ(no_mb[3], 1.0f / 7);
  EXPECT_THROW(train::adversarial_weights(c, {false, false, false, false}), std::invalid_argument);
}

TEST(Confusion, PerClassAndWeightedF1ByHand) {
  train::Confusion c(4);
  // Class 0: 3 frames, 2 right, 1 called 1; class 1: 1 frame, right; 1 frame of class 2 called 0.
  c.add(0, 0);
  c.add(0, 0);
  c.add(1, 0);
  c.add(1, 1);
  c.add(0, 2);
  c.add(3, -1);  // unannotated: ignored
  EXPECT_EQ(c.total(), 5);
  EXPECT_NEAR(c.f1(0), 2.0 * 2 / (3 + 3), 1e-12);  // tp 2, predicted 3, actual 3
  EXPECT_NEAR(c.f1(1), 2.0 * 1 / (2 + 1), 1e-12);
  EXPECT_EQ(c.f1(2), 0.0);
  EXPECT_EQ(c.f1(3), 0.0);
  EXPECT_NEAR(c.weighted_f1(), (3 * (2.0 / 3) + 1 * (2.0 / 3) + 1 * 0.0) / 5, 1e-12);
  EXPECT_NEAR(c.accuracy(), 3.0 / 5, 1e-12);
}

TEST(BatchOrder, APermutationPerEpochFromTheSeedAlone) {
  train::BatchOrder a(7, 1, 2), b(7, 1, 2), other(7, 2, 2);
  std::vector<std::size_t> seen;
  for (long s = 0; s < 7; ++s) seen.push_back(a.at(s));
  std::vector<std::size_t> sorted = seen;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6})) << "each batch once per epoch";
  // Random access (a resumed run) gives the same as the sequence.
  EXPECT_EQ(b.at(12), a.at(12));
  EXPECT_EQ(b.at(3), seen[3]);
  bool differs = false;
  for (long s = 0; s < 7; ++s) differs = differs || other.at(s) != seen[size_t(s)];
  EXPECT_TRUE(differs) << "another seed, another order";
}

const char* kTinyTrain = R"(
[train]
batch = 4
log_every = 1000
checkpoint_every = 10
[train.classifier]
steps = 80
validate_every = 40
learning_rate = 0.01
[train.pretrain]
steps = 60
history_every = 20
learning_rate = 0.01
[train.phase_pretrain]
max_steps = 30
[train.motion_pretrain]
steps = 20
[train.adversarial]
steps = 20
)";

// A tiny config: the shared tiny networks (tests/train/tiny_networks.toml) and every stage a few
// dozen steps on a 2-minute corpus.
std::string tiny_config() {
  std::ifstream in(GESTURECL_SOURCE_DIR "/tests/train/tiny_networks.toml");
  std::ostringstream text;
  text << in.rdbuf() << kTinyTrain;
  return text.str();
}

class TrainRunTest : public ::testing::Test {
 protected:
  // A 2-minute synthetic corpus in two takes, prepared with the tiny config, once per process.
  static void SetUpTestSuite() {
    if (std::system("command -v espeak-ng >/dev/null 2>&1") != 0) {
      skip_ = "espeak-ng is not installed (scripts/install-deps.sh installs it)";
      return;
    }
    corpus_ = new testing::ScratchDir("gesturecl_train_corpus");
    data::SynthOptions so;
    so.minutes = 2;
    so.seed = 5;
    so.take_seconds = 60;
    data::synthesize_corpus(corpus_->file("corpus"), so, [](const std::string&) {});
    const config::Config c = config::parse_config(tiny_config(), "tiny.toml");
    cache_ = corpus_->file("cache");
    data::prepare_dataset(corpus_->file("corpus"), cache_, c,
                           config::load_joint_map(config::joint_map_path(c, "synthetic")), [](const std::string&) {});
  }
  static void TearDownTestSuite() { delete corpus_; }
  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << skip_;
  }
  config::Config config() const { return config::parse_config(tiny_config(), "tiny.toml"); }
  static std::vector<float> values(const std::string& path, const std::string& tensor) {
    const io::TensorFile f = io::read_safetensors(path);
    const auto& v = f.tensors.at(tensor).values;
    return std::vector<float>(v.begin(), v.end());
  }
  static std::vector<nlohmann::json> log_of(const std::string& dir, const std::string& stage) {
    std::vector<nlohmann::json> out;
    std::ifstream in(dir + "/metrics.jsonl");
    for (std::string l; std::getline(in, l);) {
      const auto j = nlohmann::json::parse(l);
      if (j.value("stage", "") == stage && !j.contains("summary")) out.push_back(j);
    }
    return out;
  }
  static double mean_of(const std::vector<nlohmann::json>& lines, const std::string& key, size_t from, size_t to) {
    double s = 0;
    for (size_t i = from; i < to; ++i) s += lines[i].at(key).get<double>();
    return s / double(to - from);
  }
  static testing::ScratchDir* corpus_;
  static std::string cache_, skip_;
};
testing::ScratchDir* TrainRunTest::corpus_ = nullptr;
std::string TrainRunTest::cache_, TrainRunTest::skip_;

TEST_F(TrainRunTest, TheWholeScheduleLearnsAndIsDeterministic) {
  testing::ScratchDir out("gesturecl_train_run");
  const std::string root = out.path().string();
  const config::Config c = config();
  const auto run_once = [&](const std::string& dir) {
    data::DatasetCache cache = data::read_cache(cache_);
    const eval::Validation held_out(cache.takes, cache.validation, cache.normalisation, data::window_options(c));
    ASSERT_FALSE(held_out.empty());
    train::TrainRun run(testing::test_context(), c, std::move(cache), dir, {}, nullptr, &held_out);
    train::run_schedule(run);
  };
  const std::string a = root + "/a", b = root + "/b";
  run_once(a);
  for (const char* f : {"config.toml", "classifier.safetensors", "pretrain.safetensors", "phase_pretrain.safetensors",
                        "motion_pretrain.safetensors", "adversarial.safetensors", "model.safetensors",
                        "history/h_0000.safetensors", "history/h_0003.safetensors", "metrics.jsonl"}) {
    EXPECT_TRUE(fs::exists(a + "/" + f)) << f;
  }
  EXPECT_FALSE(fs::exists(a + "/resume.safetensors")) << "removed when the stage finished";
  EXPECT_FALSE(fs::exists(a + "/history/h_0004.safetensors")) << "60 steps, a snapshot every 20: h0 .. h3";

  // The losses that must fall: the classifier's cross-entropy and the generator's MSE.
  const auto cls = log_of(a, "classifier"), pre = log_of(a, "pretrain");
  ASSERT_EQ(cls.size(), 80u);
  ASSERT_EQ(pre.size(), 60u);
  EXPECT_LT(mean_of(cls, "loss", 70, 80), 0.8 * mean_of(cls, "loss", 0, 10));
  EXPECT_LT(mean_of(pre, "mse", 50, 60), 0.9 * mean_of(pre, "mse", 0, 10));
  // Nothing diverged in adversarial training (a NaN would have stopped the run).
  const auto adv = log_of(a, "adversarial");
  ASSERT_EQ(adv.size(), 20u);
  for (const auto& l : adv) EXPECT_TRUE(std::isfinite(l.at("generator_loss").get<double>()));
  for (const auto& l : adv) EXPECT_TRUE(l.contains("mse")) << "the objective step after every step (objective_every 1)";
  // The validation measures at the log steps: the output view's wrist speed, jerk and eq. 4.
  int validated = 0;
  for (const auto& l : adv) {
    if (!l.contains("validation")) continue;
    ++validated;
    for (const char* k : {"wrist_speed_cm_s", "wrist_jerk_cm_s3", "window_jump_cm2"}) {
      ASSERT_TRUE(l["validation"].contains(k)) << k;
      EXPECT_GT(l["validation"][k]["real"].get<double>(), 0.0) << k;
      EXPECT_TRUE(std::isfinite(l["validation"][k]["generated"].get<double>())) << k;
    }
  }
  EXPECT_GE(validated, 1);

  // The classifier is frozen: bit-identical from its stage to the final model.
  const std::string w = "phase_classifier.bilstm.weight_hh_l0";
  EXPECT_EQ(values(a + "/classifier.safetensors", w), values(a + "/adversarial.safetensors", w));
  EXPECT_EQ(values(a + "/classifier.safetensors", w), values(a + "/model.safetensors", w));
  // The model's generator is the adversarial one, not the pretrained one.
  const std::string gw = "generator.gru.weight_hh_l0";
  EXPECT_EQ(values(a + "/model.safetensors", gw), values(a + "/adversarial.safetensors", gw));
  EXPECT_NE(values(a + "/model.safetensors", gw), values(a + "/pretrain.safetensors", gw));
  EXPECT_EQ(nn::read_checkpoint_info(a + "/model.safetensors").stage, "adversarial");

  // Same config, seed, data and device: the same bits.
  run_once(b);
  for (const char* f : {"classifier.safetensors", "pretrain.safetensors", "phase_pretrain.safetensors",
                        "motion_pretrain.safetensors", "adversarial.safetensors", "model.safetensors"}) {
    const io::TensorFile fa = io::read_safetensors(a + "/" + f), fb = io::read_safetensors(b + "/" + f);
    for (const auto& [name, t] : fa.tensors) EXPECT_EQ(t.values, fb.tensors.at(name).values) << f << " " << name;
  }
}

// The fresh discriminators of the adversarial stage start from their initialisation, and an
// ablation (--without minibatch) leaves that discriminator untouched.
TEST_F(TrainRunTest, FreshDiscriminatorsAndAnAblation) {
  testing::ScratchDir out("gesturecl_train_ablation");
  const config::Config c = config();
  train::TrainOptions o;
  o.active = {true, true, false, true};
  train::TrainRun run(testing::test_context(), c, data::read_cache(cache_), out.path().string(), o);
  const std::vector<float> mb0 = run.nets.minibatch_discriminator.fc_in.weight.value.download();
  const std::vector<float> disp0 = run.nets.displacement_discriminator.fc_in.weight.value.download();
  train::run_schedule(run);
  const std::string adv = out.file("adversarial.safetensors");
  EXPECT_EQ(values(adv, "minibatch_discriminator.fc_in.weight"), mb0) << "left out: never trained";
  EXPECT_NE(values(adv, "displacement_discriminator.fc_in.weight"), disp0) << "trained from its init";
  nn::Networks fresh(testing::test_context(), c.networks);
  fresh.init(c.seed);
  EXPECT_EQ(fresh.displacement_discriminator.fc_in.weight.value.download(), disp0)
      << "the displacement discriminator started from the seed's initialisation";
  const auto adv_log = log_of(out.path().string(), "adversarial");
  EXPECT_FALSE(adv_log.at(0).contains("minibatch"));
  EXPECT_TRUE(adv_log.at(0).contains("displacement"));
}

// Without the phase discriminator (--without phase, or a dataset without phase annotations) no
// stage needs the classifier: neither it nor the phase discriminator is trained, the model holds
// the generator alone, and eval leaves the phase measures out.
TEST_F(TrainRunTest, WithoutPhaseTheClassifierIsLeftOut) {
  testing::ScratchDir out("gesturecl_train_no_phase");
  const std::string dir = out.path().string();
  const config::Config c = config();
  train::TrainOptions o;
  o.active = {false, true, true, true};
  {
    train::TrainRun run(testing::test_context(), c, data::read_cache(cache_), dir, o);
    train::run_schedule(run);
  }
  EXPECT_FALSE(fs::exists(dir + "/classifier.safetensors"));
  EXPECT_FALSE(fs::exists(dir + "/phase_pretrain.safetensors"));
  for (const char* f : {"pretrain.safetensors", "motion_pretrain.safetensors", "adversarial.safetensors"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  EXPECT_TRUE(log_of(dir, "classifier").empty());
  const auto adv = log_of(dir, "adversarial");
  ASSERT_EQ(adv.size(), 20u);
  EXPECT_FALSE(adv.at(0).contains("phase"));
  EXPECT_TRUE(adv.at(0).contains("motion"));
  EXPECT_EQ(nn::read_checkpoint_info(dir + "/model.safetensors").networks, std::vector<std::string>{"generator"});

  std::string text;
  eval::EvalOptions eo;
  eo.cache = cache_;
  const nlohmann::json r = eval::evaluate_run(testing::test_context(), dir, eo, text);
  EXPECT_FALSE(r.contains("classifier"));
  EXPECT_FALSE(r.contains("phases"));
  EXPECT_FALSE(r["output"].contains("phases_vs_annotation"));
  EXPECT_FALSE(r["output"]["beats"]["stroke_onsets_on_peaks"].contains("generated"));
  EXPECT_GT(r["output"]["beats"]["beat_consistency"]["real"].get<double>(), 0.0);
  EXPECT_GT(r["output"]["at_100fps"]["wrist_speed_cm_s"]["generated"].get<double>(), 0.0);
  EXPECT_NE(text.find("classifier: none in the model"), std::string::npos) << text;
}

// A later stage without the earlier one's result is refused, naming the missing file.
TEST_F(TrainRunTest, AMissingStageResultIsRefused) {
  testing::ScratchDir out("gesturecl_train_missing");
  train::TrainOptions o;
  o.stages = {"adversarial"};
  const config::Config c = config();
  train::TrainRun run(testing::test_context(), c, data::read_cache(cache_), out.path().string(), o);
  testing::expect_refusal<std::runtime_error>([&] { train::run_schedule(run); },
                                              {"pretrain.safetensors: missing; stage pretrain has not run"});
}

}  // namespace
}  // namespace gesturecl
