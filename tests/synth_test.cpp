// The synthetic corpus (`gesturecl synth`, data/synth_*.hpp): the same seed gives the same
// files; `prepare` reads a generated corpus unchanged; the motion has the structure its phases
// claim (wrists fastest in strokes, still in holds and at rest); strokes sit on the speech's
// prosodic peaks; the skeleton's bones keep their lengths; the phases cover the take.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "data/synth/synth_corpus.hpp"
#include "data/synth/synth_motion.hpp"
#include "data/dataset_cache.hpp"
#include "tests/test_files.hpp"


namespace gesturecl {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

class SynthTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root = fs::temp_directory_path() / ("gesturecl_synth_" + std::to_string(::getpid()));
    data::SynthOptions o;
    o.minutes = 1.0;
    o.seed = 5;
    o.take_seconds = 30;
    data::synthesize_corpus((root / "a").string(), o, [](const std::string& l) { std::cout << "  " << l << "\n"; });
  }
  static void TearDownTestSuite() { fs::remove_all(root); }
  static fs::path root;
};
fs::path SynthTest::root;

TEST_F(SynthTest, TheSameSeedGivesTheSameFiles) {
  data::SynthOptions o;
  o.minutes = 1.0;
  o.seed = 5;
  o.take_seconds = 30;
  data::synthesize_corpus((root / "b").string(), o, [](const std::string&) {});
  o.seed = 6;
  data::synthesize_corpus((root / "c").string(), o, [](const std::string&) {});
  for (const char* f : {"synth_001.wav", "synth_001.bvh", "synth_001.tsv", "synth_002.wav", "synth_002.bvh", "synth_002.tsv"}) {
    // Compared as strings but reported by name only (the files are megabytes).
    EXPECT_TRUE(slurp(root / "a" / f) == slurp(root / "b" / f)) << f << " differs with the same seed";
    EXPECT_TRUE(slurp(root / "a" / f) != slurp(root / "c" / f)) << f << " is the same with another seed";
  }
}

TEST_F(SynthTest, PrepareReadsTheCorpusUnchanged) {
  const config::Config config = config::default_config();
  const config::JointMap map = config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/synthetic.toml");
  const data::DatasetCache c = data::prepare_dataset((root / "a").string(), (root / "cache").string(), config, map,
                                                       [](const std::string& l) { std::cout << "  " << l << "\n"; });
  EXPECT_EQ(c.takes.size(), 2u);
  EXPECT_TRUE(c.skipped.empty());
  for (const auto& t : c.takes) {
    EXPECT_NEAR(t.frames, 3000, 2);
    EXPECT_GE(t.annotated_frames(), t.frames - 5) << "the true phases cover the take";
  }
}

struct Take {
  data::MotionClip clip;
  std::vector<data::PhaseSegment> phases;
  std::vector<float> joints;  // (frames, 63) at the clip's 120 fps
};

Take load(const fs::path& stem) {
  Take t;
  const config::JointMap map = config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/synthetic.toml");
  data::ImportOptions io;
  io.lock_root = true;
  io.root = "Hips";
  t.clip = data::import_motion(stem.string() + ".bvh", io);
  t.phases = data::read_phases(stem.string() + ".tsv");
  t.joints = data::apply_joint_map(t.clip, map, stem.string() + ".bvh");
  return t;
}

TEST_F(SynthTest, PhasesCoverTheTakeAndTheMotionMatchesThem) {
  const Take t = load(root / "a" / "synth_001");
  ASSERT_FALSE(t.phases.empty());
  EXPECT_NEAR(t.phases.front().start, 0.0, 1e-9);
  EXPECT_NEAR(t.phases.back().end, 30.0, 0.01);
  for (size_t i = 1; i < t.phases.size(); ++i) EXPECT_NEAR(t.phases[i].start, t.phases[i - 1].end, 1e-3) << "contiguous";
  EXPECT_NEAR(t.clip.fps, 120.0, 1e-3);
  // Mean wrist speed (both wrists, cm/s) per label.
  std::map<data::Phase, std::pair<double, int>> speed;
  const int F = t.clip.frames;
  for (int f = 1; f < F; ++f) {
    const double time = (f - 0.5) / t.clip.fps;
    data::Phase label = data::Phase::None;
    for (const auto& p : t.phases)
      if (time >= p.start && time < p.end) label = p.phase;
    double v = 0;
    for (int wrist : {7, 15}) {
      double d2 = 0;
      for (int c = 0; c < 3; ++c) {
        const double d = t.joints[size_t(f) * 63 + wrist * 3 + c] - t.joints[size_t(f - 1) * 63 + wrist * 3 + c];
        d2 += d * d;
      }
      v = std::max(v, std::sqrt(d2) * t.clip.fps);
    }
    speed[label].first += v;
    speed[label].second += 1;
  }
  const auto mean = [&](data::Phase p) { return speed[p].second ? speed[p].first / speed[p].second : 0.0; };
  for (const auto& [p, s] : speed) std::cout << "  " << data::phase_name(p) << ": " << s.first / s.second << " cm/s over " << s.second << " frames\n";
  EXPECT_GT(mean(data::Phase::Stroke), mean(data::Phase::Preparation));
  EXPECT_GT(mean(data::Phase::Preparation), 2 * mean(data::Phase::Hold));
  EXPECT_LT(mean(data::Phase::Hold), 0.3 * mean(data::Phase::Stroke));
  EXPECT_LT(mean(data::Phase::None), 0.3 * mean(data::Phase::Stroke));
  // The arm bones keep their lengths (the IK is consistent with the skeleton).
  const int arm = t.clip.skeleton.find("LeftArm"), fore = t.clip.skeleton.find("LeftForeArm"),
            hand = t.clip.skeleton.find("LeftHand");
  for (int f = 0; f < F; f += 97) {
    const auto a = t.clip.at(f, arm), b = t.clip.at(f, fore), c = t.clip.at(f, hand);
    EXPECT_NEAR(std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]), 28.0, 1e-3);
    EXPECT_NEAR(std::hypot(b[0] - c[0], b[1] - c[1], b[2] - c[2]), 25.0, 1e-3);
  }
}

TEST_F(SynthTest, StrokesSitOnProsodicPeaks) {
  const Take t = load(root / "a" / "synth_002");
  const data::Audio speech = data::load_speech((root / "a" / "synth_002.wav").string(), 16000);
  config::FeatureConfig fc;
  std::vector<bool> active;
  const auto peaks = data::prosodic_peaks(speech, fc, &active);
  int strokes = 0, on_peak = 0;
  for (const auto& p : t.phases) {
    if (p.phase != data::Phase::Stroke) continue;
    ++strokes;
    const double centre = 0.5 * (p.start + p.end);
    for (const auto& k : peaks) on_peak += std::abs(k.time - centre) < 0.15 ? 1 : 0;
  }
  ASSERT_GT(strokes, 5);
  EXPECT_GE(double(on_peak) / strokes, 0.9) << on_peak << " of " << strokes << " strokes within 0.15 s of a peak";
  // Rest ('none') is mostly silence; strokes are mostly speech.
  int none_active = 0, none_total = 0, stroke_active = 0, stroke_total = 0;
  for (size_t i = 0; i < active.size(); ++i) {
    const double time = (i * 160 + 160) / 16000.0;
    for (const auto& p : t.phases) {
      if (time < p.start || time >= p.end) continue;
      if (p.phase == data::Phase::None) { ++none_total; none_active += active[i]; }
      if (p.phase == data::Phase::Stroke) { ++stroke_total; stroke_active += active[i]; }
    }
  }
  EXPECT_GT(double(stroke_active) / stroke_total, 0.85);
  EXPECT_LT(double(none_active) / std::max(none_total, 1), double(stroke_active) / stroke_total);
  std::cout << "  " << strokes << " strokes, " << peaks.size() << " peaks; speech in " << 100.0 * stroke_active / stroke_total
            << " % of stroke frames, " << 100.0 * none_active / std::max(none_total, 1) << " % of rest frames\n";
}

}  // namespace
}  // namespace gesturecl
