// Datasets end to end (data/dataset.hpp, data/windows.hpp, data/dataset_cache.hpp): a folder
// of takes built from real recordings (pocketsphinx-testdata's LibriVox speech) and real motion
// capture (CMU 01_01.bvh, cut to each recording's length through our BVH writer), with good
// takes and one of each kind of bad input; `prepare` keeps the good ones, reports each bad one
// with its file and problem, and writes a cache that reads back the same. Windows, batches, the
// validation split and the normalisation on synthetic takes with known values.
#include <gtest/gtest.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "data/bvh.hpp"
#include "data/dataset.hpp"
#include "tests/reference/bvh_fk.hpp"
#include "data/dataset_cache.hpp"
#include "tests/test_files.hpp"


namespace gesturecl {
namespace {

namespace fs = std::filesystem;
const std::string kSpeech = "/usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-";
const std::string kCmu = "/usr/share/assimp/models/BVH/01_01.bvh";

// CMU frames [first, first + count) through our writer.
void write_cmu_cut(const reference::BvhFk& fk, int first, int count, const std::string& path) {
  const size_t J = fk.names.size();
  data::BvhMotion m;
  m.fps = 1.0 / fk.frame_time;
  m.frames = count;
  for (size_t j = 0; j < J; ++j) {
    m.joints.push_back({fk.end_site[j] ? "" : fk.names[j], fk.parents[j],
                        fk.has_position[j] ? std::array<double, 3>{0, 0, 0} : fk.offsets[j], bool(fk.has_position[j]),
                        bool(fk.end_site[j])});
  }
  m.translations.assign(fk.translations.begin() + long(size_t(first) * J * 3), fk.translations.begin() + long(size_t(first + count) * J * 3));
  m.rotations.assign(fk.rotations.begin() + long(size_t(first) * J * 9), fk.rotations.begin() + long(size_t(first + count) * J * 9));
  data::write_bvh(path, m);
}

double wav_seconds(const std::string& path) {
  SF_INFO info{};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  const double s = double(info.frames) / info.samplerate;
  sf_close(f);
  return s;
}

class DatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kSpeech + "0870.wav") || !fs::exists(kCmu)) {
      GTEST_SKIP() << "needs pocketsphinx-testdata and assimp-testmodels";
    }
    fs::create_directories(data_dir);
  }
  void TearDown() override { fs::remove_all(root); }
  std::string take(const std::string& name, const std::string& ext) const { return (data_dir / (name + ext)).string(); }
  fs::path root = fs::temp_directory_path() / ("gesturecl_dataset_" + std::to_string(::getpid()));
  fs::path data_dir = root / "data", cache_dir = root / "cache";
};

TEST_F(DatasetTest, PrepareKeepsGoodTakesAndReportsEachBadOne) {
  const reference::BvhFk fk = reference::bvh_forward_kinematics(kCmu);
  const auto add = [&](const std::string& name, const std::string& wav, int first, double seconds) {
    fs::copy_file(kSpeech + wav, take(name, ".wav"));
    write_cmu_cut(fk, first, int(std::lround(seconds * 120.0)), take(name, ".bvh"));
  };
  const double a = wav_seconds(kSpeech + "0870.wav"), b = wav_seconds(kSpeech + "0920.wav");
  add("good_a", "0870.wav", 0, a);
  std::ofstream(take("good_a", ".tsv")) << "start\tend\tlabel\n0.5\t1.5\tpreparation\n1.5\t2.5\tstroke\n2.5\t3.0\thold\n";
  add("good_b", "0920.wav", 900, b);
  add("bad_length", "0880.wav", 0, a);  // 3 s of speech, 7 s of motion
  add("bad_truncated", "0870.wav", 0, a);
  fs::resize_file(take("bad_truncated", ".wav"), fs::file_size(take("bad_truncated", ".wav")) / 2);
  add("bad_label", "0870.wav", 0, a);
  std::ofstream(take("bad_label", ".tsv")) << "0.5\t1.5\twiggle\n";
  add("bad_outside", "0870.wav", 0, a);
  std::ofstream(take("bad_outside", ".tsv")) << "0.5\t1.5\tstroke\n6.0\t9.0\thold\n";
  fs::copy_file(kSpeech + "0870.wav", take("bad_joint", ".wav"));
  data::write_bvh(take("bad_joint", ".bvh"),
                  data::positions_as_bvh({"Hips", "Head"}, std::vector<float>(size_t(std::lround(a * 120)) * 6, 0.0f),
                                         int(std::lround(a * 120)), 120.0));
  fs::copy_file(kSpeech + "0880.wav", take("orphan", ".wav"));

  config::Config config = config::default_config();
  config.data.validation_segments = 2;
  config.data.validation_seconds = 1.0f;
  const config::JointMap map = config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/cmu.toml");
  std::vector<std::string> lines;
  const data::DatasetCache c = data::prepare_dataset(data_dir.string(), cache_dir.string(), config, map,
                                                       [&](const std::string& l) { lines.push_back(l); });
  for (const auto& l : lines) std::cout << "  " << l << "\n";
  ASSERT_EQ(c.takes.size(), 2u);
  EXPECT_EQ(c.takes[0].name, "good_a");
  EXPECT_EQ(c.takes[1].name, "good_b");
  ASSERT_EQ(c.skipped.size(), 6u);
  const auto skipped = [&](const std::string& name, const std::string& problem) {
    for (const std::string& s : c.skipped)
      if (s.rfind(name + ":", 0) == 0) {
        EXPECT_NE(s.find(problem), std::string::npos) << s;
        return;
      }
    ADD_FAILURE() << name << " was not reported";
  };
  skipped("bad_length", "more than the tolerance of 0.5");
  skipped("bad_truncated", take("bad_truncated", ".wav") + ": truncated");
  skipped("bad_label", take("bad_label", ".tsv") + ":1: unknown phase label 'wiggle'");
  skipped("bad_outside", take("bad_outside", ".tsv") + ":2: the segment 6-9 s is outside its take");
  skipped("bad_joint", take("bad_joint", ".bvh") + ": the joint map 'cmu'");
  skipped("orphan", "no motion");

  // good_a: 100 fps features and motion, the annotated frames from 0.5 s to 3.0 s.
  const data::PreparedTake& g = c.takes[0];
  EXPECT_NEAR(g.frames, a * 100, 3);
  EXPECT_EQ(g.annotated_frames(), 250);
  EXPECT_EQ(g.phase6[49], -1);
  EXPECT_EQ(g.phase6[50], 0);
  EXPECT_EQ(g.phase6[150], 1);
  EXPECT_EQ(g.phase4[299], 2);
  EXPECT_EQ(g.phase6[300], -1);
  EXPECT_EQ(c.validation.size(), 2u);

  // The cache reads back the same.
  const data::DatasetCache r = data::read_cache(cache_dir.string());
  ASSERT_EQ(r.takes.size(), 2u);
  EXPECT_EQ(r.takes[0].speech, g.speech);
  EXPECT_EQ(r.takes[0].motion, g.motion);
  EXPECT_EQ(r.takes[0].phase6, g.phase6);
  EXPECT_EQ(r.skipped, c.skipped);
  EXPECT_EQ(r.normalisation.motion_std, c.normalisation.motion_std);
  ASSERT_EQ(r.validation.size(), c.validation.size());
  EXPECT_EQ(r.validation[0].start, c.validation[0].start);
  EXPECT_EQ(r.joint_map.name, "cmu") << "the cache records the map that gave its centimetres";
  EXPECT_DOUBLE_EQ(r.joint_map.scale, map.scale);
  EXPECT_EQ(r.joint_map.hold_frames, 1);
  std::ifstream index(cache_dir / "dataset.json");
  const std::string text((std::istreambuf_iterator<char>(index)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"motion_unit\": \"cm\""), std::string::npos);

  // A cache of format version 1 (speech rows 10 ms late, CMU motion in its own units) is refused.
  std::ofstream(cache_dir / "dataset.json") << "{\"format\": \"gesturecl-dataset\", \"format_version\": 1}";
  testing::expect_refusal<data::DataError>([&] { data::read_cache(cache_dir.string()); },
                                           {(cache_dir / "dataset.json").string(), "format version 1",
                                            "run gesturecl prepare again"});
}

// A take named in Latin-1 (not UTF-8) is kept: its name in the cache has '_' for the byte that
// JSON cannot hold, where before the whole index failed and every good take was lost.
TEST_F(DatasetTest, ATakeNamedInLatin1IsKept) {
  const reference::BvhFk fk = reference::bvh_forward_kinematics(kCmu);
  const std::string name = "caf\xe9";
  fs::copy_file(kSpeech + "0870.wav", take(name, ".wav"));
  write_cmu_cut(fk, 0, int(std::lround(wav_seconds(kSpeech + "0870.wav") * 120.0)), take(name, ".bvh"));
  config::Config config = config::default_config();
  config.data.validation_segments = 0;
  const data::DatasetCache c = data::prepare_dataset(data_dir.string(), cache_dir.string(), config,
      config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/cmu.toml"), [](const std::string&) {});
  ASSERT_EQ(c.takes.size(), 1u);
  EXPECT_EQ(c.takes[0].name, "caf_");
  const data::DatasetCache r = data::read_cache(cache_dir.string());
  ASSERT_EQ(r.takes.size(), 1u);
  EXPECT_EQ(r.takes[0].speech, c.takes[0].speech);
  EXPECT_EQ(data::utf8_name("d\xc3\xa9j\xe0 vu"), "d\xc3\xa9j_ vu") << "valid UTF-8 stays, a stray byte goes";
}

// The GENEA challenges' layouts: speech and motion in sibling folders (GENEA 2020: Audio/ and
// Motion/; 2022-23: wav/ and bvh/, beside a tsv/ of transcripts that are not phases), matched by
// name; prepare says which folders it read and, once, that no take has phase annotations. One
// name with two speech files (side by side and in wav/) is refused naming both.
TEST_F(DatasetTest, GeneaLayoutsInSiblingFolders) {
  const reference::BvhFk fk = reference::bvh_forward_kinematics(kCmu);
  const double a = wav_seconds(kSpeech + "0870.wav"), b = wav_seconds(kSpeech + "0920.wav");
  fs::create_directories(data_dir / "Audio");
  fs::create_directories(data_dir / "Motion");
  fs::create_directories(data_dir / "tsv");
  fs::copy_file(kSpeech + "0870.wav", data_dir / "Audio" / "Recording_001.wav");
  fs::copy_file(kSpeech + "0920.wav", data_dir / "Audio" / "Recording_002.wav");
  write_cmu_cut(fk, 0, int(std::lround(a * 120.0)), (data_dir / "Motion" / "Recording_001.bvh").string());
  write_cmu_cut(fk, 900, int(std::lround(b * 120.0)), (data_dir / "Motion" / "Recording_002.bvh").string());
  std::ofstream(data_dir / "tsv" / "Recording_001.tsv") << "0.10\t0.52\twell\n0.52\t0.90\tthen\n";
  fs::create_directories(data_dir / "notes");
  fs::copy_file(kSpeech + "0880.wav", data_dir / "notes" / "Recording_003.wav");  // not a layout folder

  config::Config config = config::default_config();
  config.data.validation_segments = 1;
  config.data.validation_seconds = 1.0f;
  std::vector<std::string> lines;
  const data::DatasetCache c = data::prepare_dataset(data_dir.string(), cache_dir.string(), config,
      config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/cmu.toml"),
      [&](const std::string& l) { lines.push_back(l); });
  ASSERT_EQ(c.takes.size(), 2u);
  EXPECT_EQ(c.takes[0].name, "Recording_001");
  EXPECT_EQ(c.takes[1].name, "Recording_002");
  EXPECT_TRUE(c.skipped.empty()) << c.skipped.front();
  EXPECT_EQ(c.takes[0].annotated_frames(), 0) << "tsv/ holds transcripts: not read as phases";
  const auto count = [&](const std::string& part) {
    return std::count_if(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(part) != std::string::npos; });
  };
  EXPECT_EQ(count("takes matched by name across the folders Audio/, Motion/"), 1);
  EXPECT_EQ(count("no take has phase annotations"), 1);

  // GENEA 2022-23's lower-case names; then a name with two speech files.
  const fs::path second = root / "genea2022";
  fs::create_directories(second / "wav");
  fs::create_directories(second / "bvh");
  fs::copy_file(kSpeech + "0870.wav", second / "wav" / "trn_2022_v1_000.wav");
  fs::copy_file(data_dir / "Motion" / "Recording_001.bvh", second / "bvh" / "trn_2022_v1_000.bvh");
  std::string layout;
  const std::vector<data::Take> t = data::find_takes(second.string(), nullptr, &layout);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].audio, (second / "wav" / "trn_2022_v1_000.wav").string());
  EXPECT_EQ(t[0].motion, (second / "bvh" / "trn_2022_v1_000.bvh").string());
  EXPECT_EQ(layout, "takes matched by name across the folders bvh/, wav/");
  fs::copy_file(kSpeech + "0870.wav", second / "trn_2022_v1_000.wav");
  testing::expect_refusal<data::DataError>([&] { data::find_takes(second.string()); },
                                           {"take 'trn_2022_v1_000' has two speech files",
                                            (second / "trn_2022_v1_000.wav").string(),
                                            (second / "wav" / "trn_2022_v1_000.wav").string()});
}

// CMU's conversions start every take with a T-pose frame; the map's hold_frames = 1 replaces it,
// so no joint of a prepared 01_01 take moves more than 15 cm between 10 ms frames (150 m/s would
// be needed otherwise; the T-pose frame made the fingertips jump about 70 cm).
TEST_F(DatasetTest, CmuTakesStartWithoutTheirTPose) {
  const reference::BvhFk fk = reference::bvh_forward_kinematics(kCmu);
  const double seconds = wav_seconds(kSpeech + "0870.wav");
  fs::copy_file(kSpeech + "0870.wav", take("cmu", ".wav"));
  write_cmu_cut(fk, 0, int(std::lround(seconds * 120.0)), take("cmu", ".bvh"));
  data::PrepareOptions o;
  o.joint_map = config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/cmu.toml");
  const auto largest_jump = [&](int* at) {
    const data::PreparedTake p = data::prepare_take({"cmu", take("cmu", ".wav"), take("cmu", ".bvh"), ""}, o);
    double worst = 0;
    for (int t = 1; t < p.frames; ++t)
      for (int j = 0; j < config::kModelJoints; ++j) {
        double d2 = 0;
        for (int c = 0; c < 3; ++c) {
          const double d = p.motion[(size_t(t) * config::kModelJoints + size_t(j)) * 3 + size_t(c)] -
                           p.motion[(size_t(t - 1) * config::kModelJoints + size_t(j)) * 3 + size_t(c)];
          d2 += d * d;
        }
        if (std::sqrt(d2) > worst) { worst = std::sqrt(d2); *at = t; }
      }
    return worst;
  };
  int at = -1;
  const double held = largest_jump(&at);
  std::cout << "largest jump between 10 ms frames: " << held << " cm (row " << at << ")";
  EXPECT_LT(held, 15.0);
  o.joint_map.hold_frames = 0;
  const double raw = largest_jump(&at);
  std::cout << "; with the T-pose frame kept: " << raw << " cm (row " << at << ")\n";
  EXPECT_GT(raw, 50.0) << "the file does start with a T-pose";
}

// Narrow-band audio: an 8 kHz copy of a real take holds nothing above 4 kHz, so its top mel
// filters read only the log floor after resampling to 16 kHz. prepare refuses it, naming the
// file, its rate and the effect, unless [data] allow_narrowband, and then warns.
TEST_F(DatasetTest, NarrowBandAudioIsRefusedUnlessAllowed) {
  const reference::BvhFk fk = reference::bvh_forward_kinematics(kCmu);
  const data::Audio wide = data::read_audio(kSpeech + "0870.wav");
  const data::Audio narrow = data::resample(wide, 8000);
  SF_INFO info{};
  info.channels = 1;
  info.samplerate = 8000;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(take("phone", ".wav").c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr);
  sf_writef_float(f, narrow.samples.data(), sf_count_t(narrow.samples.size()));
  sf_close(f);
  write_cmu_cut(fk, 0, int(std::lround(wide.seconds() * 120.0)), take("phone", ".bvh"));
  data::PrepareOptions o;
  o.joint_map = config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/cmu.toml");
  const data::Take t{"phone", take("phone", ".wav"), take("phone", ".bvh"), ""};
  testing::expect_refusal<data::DataError>([&] { data::prepare_take(t, o); },
                                           {take("phone", ".wav"), "recorded at 8000 Hz", "nothing above 4000 Hz",
                                            "6 of the 26 mel filters", "allow_narrowband"});
  o.allow_narrowband = true;
  const data::PreparedTake p = data::prepare_take(t, o);
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_NE(p.warnings[0].find("recorded at 8000 Hz"), std::string::npos) << p.warnings[0];
  // What it does: the MFCCs of the narrow-band copy against the wide-band original.
  const data::PreparedTake w = data::prepare_take({"wide", kSpeech + "0870.wav", take("phone", ".bvh"), ""}, o);
  EXPECT_TRUE(w.warnings.empty());
  double lowest = 1;
  for (int k = 1; k < 26; ++k) {
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    const int n = std::min(p.frames, w.frames);
    for (int r = 0; r < n; ++r) {
      const double x = p.speech[size_t(r) * 27 + size_t(k)], y = w.speech[size_t(r) * 27 + size_t(k)];
      sx += x; sy += y; sxx += x * x; syy += y * y; sxy += x * y;
    }
    const double cov = sxy / n - sx / n * sy / n;
    lowest = std::min(lowest, cov / std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n)));
  }
  std::cout << "lowest MFCC correlation, 8 kHz copy vs 16 kHz original: " << lowest << "\n";
  EXPECT_LT(lowest, 0.9) << "the narrow band does change the features";
}

// Speech row t and motion row t describe the same instant, t * 10 ms: a take whose tone starts
// at 1.5 s and whose left wrist moves at 1.5 s has its first loud speech row (c0 past halfway
// from silence to the tone) and its first moved motion row both at 150. Before the speech
// frames were centred on t * hop, the speech onset showed at row 149.
TEST(Dataset, SpeechAndMotionRowsDescribeTheSameInstant) {
  testing::ScratchDir dir("gesturecl_align");
  const int rate = 16000;
  std::vector<float> audio(size_t(3 * rate), 0.0f);
  for (size_t i = size_t(1.5 * rate); i < audio.size(); ++i) audio[i] = 0.3f * float(std::sin(2 * M_PI * 200.0 * double(i) / rate));
  SF_INFO info{};
  info.channels = 1;
  info.samplerate = rate;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  SNDFILE* f = sf_open(dir.file("t.wav").c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr);
  sf_writef_float(f, audio.data(), sf_count_t(audio.size()));
  sf_close(f);

  const config::JointMap map = config::load_joint_map(GESTURECL_SOURCE_DIR "/configs/joint_maps/synthetic.toml");
  std::vector<std::string> names = {map.root};
  for (const auto& candidates : map.joints) names.push_back(candidates.front());
  const int frames = 360, wrist = 1 + config::model_joint("left_wrist");  // 3 s at 120 fps
  std::vector<float> positions(size_t(frames) * names.size() * 3, 0.0f);
  const size_t head = 1 + size_t(config::model_joint("head"));
  for (int t = 0; t < frames; ++t) positions[(size_t(t) * names.size() + head) * 3 + 1] = 60.0f;  // 60 cm up
  for (int t = 180; t < frames; ++t) positions[(size_t(t) * names.size() + size_t(wrist)) * 3] = 10.0f;  // from 1.5 s
  data::write_bvh(dir.file("t.bvh"), data::positions_as_bvh(names, positions, frames, 120.0));

  data::PrepareOptions o;
  o.joint_map = map;
  const data::PreparedTake p = data::prepare_take({"t", dir.file("t.wav"), dir.file("t.bvh"), ""}, o);
  ASSERT_GT(p.frames, 200);
  const auto c0 = [&](int t) { return p.speech[size_t(t) * 27]; };
  const float half = 0.5f * (c0(50) + c0(250));
  int speech_onset = -1, motion_onset = -1;
  for (int t = 0; t < p.frames && speech_onset < 0; ++t)
    if (c0(t) > half) speech_onset = t;
  for (int t = 0; t < p.frames && motion_onset < 0; ++t)
    if (p.motion[(size_t(t) * config::kModelJoints + size_t(wrist - 1)) * 3] > 5.0f) motion_onset = t;
  EXPECT_EQ(motion_onset, 150);
  EXPECT_EQ(speech_onset, 150);
}

// Synthetic takes with known values: frame f of take k has speech feature j = 1000k + f + j and
// motion value j = -(f + j).
data::PreparedTake synthetic_take(int k, int frames) {
  data::PreparedTake t;
  t.name = "t" + std::to_string(k);
  t.frames = frames;
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < 27; ++j) t.speech.push_back(float(1000 * k + f + j));
    for (int j = 0; j < 63; ++j) t.motion.push_back(float(-(f + j)));
    t.phase6.push_back(f % 6);
    t.phase4.push_back(f % 4);
  }
  return t;
}

TEST(Windows, TwentyFpsFromFiveOffsetsAndConsecutiveBatches) {
  const std::vector<data::PreparedTake> takes = {synthetic_take(0, 2000), synthetic_take(1, 1003)};
  // Take 0: 400 frames at 20 fps per offset -> 4 windows of 100 per offset, 20 in all; take 1:
  // 201 (offsets 0-2) or 200 frames -> 2 windows per offset, 10 in all.
  const auto train_all = data::make_windows(takes, {}, data::Split::Train);
  EXPECT_EQ(train_all.size(), 30u);
  // A validation segment of take 0 over 100 fps frames [500, 1500): windows inside it are
  // validation, windows touching it neither.
  const std::vector<data::Segment> val = {{0, 500, 1500}};
  const auto v = data::make_windows(takes, val, data::Split::Validation);
  const auto t = data::make_windows(takes, val, data::Split::Train);
  for (const auto& w : v) {
    EXPECT_EQ(w.take, 0);
    EXPECT_GE(w.offset + 5 * w.start, 500);
    EXPECT_LE(w.offset + 5 * (w.start + 99), 1499);
  }
  // Per offset, starts 100 (frames 500+o .. 995+o) and 200 (1000+o .. 1495+o) lie inside it;
  // starts 0 and 300 touch nothing and stay in training, with take 1's 10.
  EXPECT_EQ(v.size(), 10u);
  EXPECT_EQ(t.size(), 10u + 10u);
  const auto batches = data::make_batches(train_all, 2);
  for (const auto& b : batches) {
    ASSERT_EQ(b.size(), 2u);
    EXPECT_EQ(b[0].take, b[1].take);
    EXPECT_EQ(b[0].offset, b[1].offset);
    EXPECT_EQ(b[1].start, b[0].start + 100) << "consecutive windows";
  }
  EXPECT_EQ(batches.size(), 10u + 5u);
  // With a gap (the validation windows removed), windows before and after it do not pair.
  for (const auto& b : data::make_batches(t, 2)) EXPECT_EQ(b[1].start, b[0].start + 100);

  data::Normalisation z;
  z.speech_mean.assign(27, 10.0f);
  z.speech_std.assign(27, 2.0f);
  z.motion_mean.assign(63, 0.0f);
  z.motion_std.assign(63, 1.0f);
  const data::Batch batch = data::fill_batch(batches[0], takes, z, 6);
  ASSERT_EQ(batch.T, 100);
  ASSERT_EQ(batch.B, 2);
  // Time-major (T, B, F): element (t, b, j) is 100 fps frame offset + 5 (start + t).
  for (int tt : {0, 1, 99})
    for (int b = 0; b < 2; ++b) {
      const auto& w = batches[0][size_t(b)];
      const int f = w.offset + 5 * (w.start + tt);
      EXPECT_FLOAT_EQ(batch.speech[(size_t(tt) * 2 + b) * 27 + 3], (1000.0f * w.take + f + 3 - 10.0f) / 2.0f);
      EXPECT_FLOAT_EQ(batch.motion[(size_t(tt) * 2 + b) * 63 + 5], -(f + 5.0f));
      EXPECT_EQ(batch.labels[size_t(tt) * 2 + b], f % 6);
    }
}

// The generator's warm-up (WindowOptions::warmup P): context holds the P speech frames of the
// same offset before each window, then the window's own (its last T frames are speech), and a
// window at the take's start repeats its first frame; SpeechFrames::Mean averages the `window`
// 100 fps frames centred on each 20 fps one (the take's edges repeat the edge frame).
TEST(Windows, WarmUpContextAndMeanSpeechFrames) {
  const std::vector<data::PreparedTake> takes = {synthetic_take(0, 2000)};
  const auto windows = data::make_windows(takes, {}, data::Split::Train);
  data::Normalisation z;
  z.speech_mean.assign(27, 0.0f);
  z.speech_std.assign(27, 1.0f);
  z.motion_mean.assign(63, 0.0f);
  z.motion_std.assign(63, 1.0f);
  std::vector<data::Window> batch;
  for (const data::Window& w : windows)
    if (w.offset == 2 && (w.start == 0 || w.start == 100)) batch.push_back(w);
  ASSERT_EQ(batch.size(), 2u);
  data::WindowOptions o;
  o.warmup = 7;
  const data::Batch b = data::fill_batch(batch, takes, z, 6, o);
  ASSERT_EQ(b.P, 7);
  ASSERT_EQ(b.context.size(), size_t(107) * 2 * 27);
  for (int t = -7; t < 100; ++t)
    for (int k = 0; k < 2; ++k) {
      const int f = 2 + 5 * std::max(batch[size_t(k)].start + t, 0);
      EXPECT_EQ(b.context[(size_t(t + 7) * 2 + k) * 27 + 4], float(f + 4)) << "t " << t << ", window " << k;
      if (t >= 0) {
        EXPECT_EQ(b.context[(size_t(t + 7) * 2 + k) * 27 + 4], b.speech[(size_t(t) * 2 + k) * 27 + 4]);
      }
    }
  EXPECT_TRUE(data::fill_batch(batch, takes, z, 6).context.empty());
  // Mean: the values are linear in the frame, so the mean of f-2 .. f+2 is f's own away from the
  // edges; at the take's first frame the edge repeats: (0 + 0 + 0 + 1 + 2) / 5.
  float frame[27];
  const config::SpeechFrames mean5 = {config::SpeechFrames::Mean, 5}, mean25 = {config::SpeechFrames::Mean, 25};
  data::speech_frame(takes[0].speech, 2000, 27, 500, mean5, frame);
  EXPECT_NEAR(frame[3], 503.0f, 1e-3);
  data::speech_frame(takes[0].speech, 2000, 27, 0, mean5, frame);
  EXPECT_NEAR(frame[0], 0.6f, 1e-5);
  // 25 frames: f-12 .. f+12; at frame 3 the first 9 (f-12 .. f-4) repeat frame 0:
  // (9 * 0 + 0 + 1 + ... + 15) / 25 = 120 / 25.
  data::speech_frame(takes[0].speech, 2000, 27, 500, mean25, frame);
  EXPECT_NEAR(frame[3], 503.0f, 1e-3);
  data::speech_frame(takes[0].speech, 2000, 27, 3, mean25, frame);
  EXPECT_NEAR(frame[0], 4.8f, 1e-4);
  data::speech_frame(takes[0].speech, 2000, 27, 1999, {config::SpeechFrames::Pick, 25}, frame);
  EXPECT_EQ(frame[0], 1999.0f) << "pick ignores the window";
}

// Generation's 100 fps motion from one 20 fps stream (data::interpolate_stream): it passes
// through every stream frame, reproduces a straight path everywhere and a parabola between its
// second and next-to-last frames (Catmull-Rom's tangents are exact there), and refuses a
// stream whose size is not its frames.
TEST(Windows, TheOneHundredFpsMotionPassesThroughItsTwentyFpsFrames) {
  const int T = 9, V = 2;
  std::vector<float> line(size_t(T) * V), parabola(size_t(T) * V);
  for (int t = 0; t < T; ++t) {
    line[size_t(t) * V] = 3.0f * t - 4.0f;
    line[size_t(t) * V + 1] = -0.5f * t;
    parabola[size_t(t) * V] = float(t * t);
    parabola[size_t(t) * V + 1] = float(2 * t * t - 7 * t);
  }
  const std::vector<float> a = data::interpolate_stream(line, T, V), b = data::interpolate_stream(parabola, T, V);
  ASSERT_EQ(a.size(), size_t(5 * (T - 1) + 1) * V);
  for (int i = 0; i < 5 * (T - 1) + 1; ++i) {
    const double u = i / 5.0;
    EXPECT_NEAR(a[size_t(i) * V], 3.0 * u - 4.0, 1e-5) << i;
    EXPECT_NEAR(a[size_t(i) * V + 1], -0.5 * u, 1e-5) << i;
    if (i % 5 == 0) {
      EXPECT_EQ(b[size_t(i) * V], parabola[size_t(i / 5) * V]) << "frame " << i << " is stream frame " << i / 5;
      EXPECT_EQ(b[size_t(i) * V + 1], parabola[size_t(i / 5) * V + 1]);
    }
    if (i >= 5 && i <= 5 * (T - 2)) {
      EXPECT_NEAR(b[size_t(i) * V], u * u, 1e-4) << i;
      EXPECT_NEAR(b[size_t(i) * V + 1], 2 * u * u - 7 * u, 1e-4) << i;
    }
  }
  EXPECT_EQ(data::interpolate_stream({1.0f, 2.0f}, 1, 2), (std::vector<float>{1.0f, 2.0f}));
  EXPECT_THROW(data::interpolate_stream({1.0f, 2.0f, 3.0f}, 2, 2), std::invalid_argument);
}

TEST(Windows, ValidationSegmentsAndNormalisationFromTrainingFramesOnly) {
  const std::vector<data::PreparedTake> takes = {synthetic_take(0, 60000), synthetic_take(1, 40000)};
  const auto segs = data::choose_validation(takes, 13, 30.0, 7);
  ASSERT_EQ(segs.size(), 13u);
  for (size_t i = 0; i < segs.size(); ++i) {
    EXPECT_EQ(segs[i].end - segs[i].start, 3000);
    EXPECT_LE(segs[i].end, takes[size_t(segs[i].take)].frames);
    if (i > 0 && segs[i].take == segs[i - 1].take) {
      EXPECT_GE(segs[i].start, segs[i - 1].end) << "no overlap";
    }
  }
  EXPECT_EQ(data::choose_validation(takes, 13, 30.0, 7)[5].start, segs[5].start) << "the same seed, the same split";
  EXPECT_NE(data::choose_validation(takes, 13, 30.0, 8)[5].start, segs[5].start) << "another seed, another split";
  // Only 2 segments of 30 s fit in two 40 s takes.
  EXPECT_LE(data::choose_validation({synthetic_take(0, 4000), synthetic_take(1, 4000)}, 13, 30.0, 1).size(), 2u);

  // Every frame of these takes is annotated; with nothing annotated anywhere, segments come from
  // all frames as well.
  std::vector<data::PreparedTake> bare = {synthetic_take(0, 80000)};  // 13 segments are under half of it
  bare[0].phase6.assign(80000, data::kUnannotated);
  bare[0].phase4.assign(80000, data::kUnannotated);
  EXPECT_EQ(data::choose_validation(bare, 13, 30.0, 7).size(), 13u);

  // Normalisation: motion value 0 of take frames f is -f; over training frames only.
  const std::vector<data::PreparedTake> one = {synthetic_take(0, 100)};
  const data::Normalisation z = data::compute_normalisation(one, {{0, 50, 100}});
  EXPECT_NEAR(z.motion_mean[0], -24.5, 1e-4);  // the mean of -0 .. -49
  EXPECT_NEAR(z.motion_std[0], std::sqrt((50.0 * 50.0 - 1) / 12.0), 1e-3);
}

// Paper §4.2: the validation segments come out of the annotated minutes. A corpus of an
// unannotated take, an annotated one, and one annotated in two runs with a gap: every segment
// lies in annotated time, none crosses the gap, and the unannotated take gives none.
TEST(Windows, ValidationSegmentsComeFromAnnotatedTimeOnly) {
  std::vector<data::PreparedTake> takes = {synthetic_take(0, 60000), synthetic_take(1, 20000),
                                           synthetic_take(2, 9000)};
  takes[0].phase6.assign(60000, data::kUnannotated);
  takes[0].phase4.assign(60000, data::kUnannotated);
  // Take 2: frames [4000, 5000) unannotated; runs [0, 4000) and [5000, 9000) hold one 30 s
  // segment each.
  for (int f = 4000; f < 5000; ++f) takes[2].phase6[size_t(f)] = takes[2].phase4[size_t(f)] = data::kUnannotated;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto segs = data::choose_validation(takes, 13, 30.0, seed);
    ASSERT_FALSE(segs.empty());
    for (const auto& s : segs) {
      EXPECT_NE(s.take, 0) << "seed " << seed << ": a segment on the unannotated take";
      for (int f = s.start; f < s.end; ++f) {
        ASSERT_NE(takes[size_t(s.take)].phase6[size_t(f)], data::kUnannotated)
            << "seed " << seed << ": segment [" << s.start << ", " << s.end << ") of take " << s.take
            << " crosses unannotated frame " << f;
      }
    }
  }
  // 6 segments fit in take 1's 200 s and 2 in take 2's runs: at most 8, fewer than 13.
  EXPECT_LE(data::choose_validation(takes, 13, 30.0, 3).size(), 8u);
}

// Validation never takes more than half of all frames: two 30 s takes give one 30 s segment, not
// two that would leave training nothing.
TEST(Windows, ValidationLeavesHalfTheFramesToTraining) {
  const std::vector<data::PreparedTake> takes = {synthetic_take(0, 3000), synthetic_take(1, 3000)};
  for (std::uint64_t seed = 1; seed <= 5; ++seed) EXPECT_EQ(data::choose_validation(takes, 13, 30.0, seed).size(), 1u);
  const std::vector<data::PreparedTake> one = {synthetic_take(0, 3000)};
  EXPECT_TRUE(data::choose_validation(one, 13, 30.0, 1).empty());
}

}  // namespace
}  // namespace gesturecl
