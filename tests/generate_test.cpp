// Generation (eval/generate.hpp, data/motion_export.hpp, `gesturecl generate`): a small model
// saved as a run would save it generates from real speech (pocketsphinx-testdata's LibriVox
// recordings); the 20 fps output is the generator's one stream, run by hand and de-normalised,
// and the 100 fps output passes through it every fifth frame; the 100 fps motion is smooth (no
// faster than its 20 fps frames say, no 20 Hz line), where interleaving the five offsets was
// not; a 10-minute recording works and its first 50 s equal a 50 s prefix's (no windows, so no
// seams); every format reads back (BVH through assimp); bad input is refused with the file and
// the problem.
#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "data/features.hpp"
#include "config/model_skeleton.hpp"
#include "data/motion.hpp"
#include "data/motion_export.hpp"
#include "nn/checkpoint.hpp"
#include "tests/network_test_util.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/test_files.hpp"
#include "data/dataset_cache.hpp"
#include "eval/generate.hpp"
#include "eval/motion_metrics.hpp"

namespace gesturecl {
namespace {

namespace fs = std::filesystem;
using namespace testing;
const std::string kSpeech = "/usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-";

const char* kConfig = R"(
[model]
frames = 20
[generator]
dense = 16
gru = 12
)";

data::Normalisation some_normalisation() {
  data::Normalisation z;
  z.speech_mean = to_float(random_values(27, 1, -5.0, 5.0));
  z.speech_std = to_float(random_values(27, 2, 0.5, 20.0));
  z.motion_mean = to_float(random_values(63, 3, -30.0, 30.0));
  z.motion_std = to_float(random_values(63, 4, 1.0, 10.0));
  return z;
}

// A model file as `gesturecl train` writes one: networks, config and normalisation.
void save_model(const std::string& path, const std::string& normalisation, bool with_generator = true) {
  const config::Config c = config::parse_config(kConfig, "generate_test.toml");
  nn::Networks nets(test_context(), c.networks);
  nets.init(7);
  nn::CheckpointInfo info = checkpoint_info(kConfig, "adversarial", 0);
  info.normalisation = normalisation;
  if (with_generator) {
    nn::save_checkpoint(path, {&nets.generator, &nets.phase_classifier}, info);
  } else {
    nn::save_checkpoint(path, {&nets.phase_classifier}, info);
  }
}

void write_wav(const std::string& path, const std::vector<float>& samples, int rate) {
  SF_INFO info{};
  info.channels = 1;
  info.samplerate = rate;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr);
  sf_writef_float(f, samples.data(), sf_count_t(samples.size()));
  sf_close(f);
}

class GenerateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kSpeech + "0870.wav")) GTEST_SKIP() << "needs pocketsphinx-testdata";
    save_model(model_path(), data::normalisation_json(some_normalisation()));
  }
  std::string model_path() const { return dir.file("model.safetensors"); }
  ScratchDir dir{"gesturecl_generate"};
};

TEST_F(GenerateTest, OneStreamOfTheGeneratorDenormalised) {
  Context& ctx = test_context();
  eval::Model m = eval::load_model(ctx, dir.path().string());  // the run folder works too
  const std::string wav = kSpeech + "0870.wav";
  const eval::Generated g100 = eval::generate_motion(ctx, m, wav, {});
  eval::GenerateOptions o20;
  o20.fps = 20;
  const eval::Generated g20 = eval::generate_motion(ctx, m, wav, o20);

  // By hand: the features, offset 0 (100 fps frames 0, 5, 10, ...) as a batch of one, de-normalised.
  const data::SpeechFeatures f = data::extract_features(data::load_speech(wav, 16000), m.config.features, wav);
  const int T = (f.frames + 4) / 5, S = 27, J = 63;
  ASSERT_EQ(g20.frames, T);
  ASSERT_EQ(g100.frames, 5 * (T - 1) + 1) << "the 100 fps output ends at the last 20 fps frame";
  EXPECT_LE(g100.frames, f.frames);
  EXPECT_EQ(g100.fps, 100);
  EXPECT_EQ(g20.fps, 20);
  EXPECT_NEAR(g100.speech_seconds, 7.1, 0.05);
  const data::Normalisation z = some_normalisation();
  std::vector<float> x(size_t(T) * S);
  for (int t = 0; t < T; ++t)
    data::speech_frame(f.values, f.frames, S, 5 * t, m.config.speech_frames, &x[size_t(t) * S]);
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < S; ++j) x[size_t(t) * S + j] = (x[size_t(t) * S + j] - z.speech_mean[size_t(j)]) / z.speech_std[size_t(j)];
  m.generator->forward(Buffer<float>(ctx, x), T, 1, false);
  const std::vector<float> y = m.generator->output().download();
  double worst = 0;
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < J; ++j) {
      const double want = double(y[size_t(t) * J + j]) * z.motion_std[size_t(j)] + z.motion_mean[size_t(j)];
      worst = std::max(worst, std::abs(g20.positions[size_t(t) * J + j] - want));
      // --fps 20 and --fps 100 describe one motion: every fifth 100 fps frame is the 20 fps one.
      ASSERT_EQ(g100.positions[size_t(5 * t) * J + j], g20.positions[size_t(t) * J + j]) << "frame " << 5 * t;
    }
  EXPECT_LT(worst, 1e-3) << "cm: the 20 fps output is offset 0's stream";
}

// The speed and spectrum of a 100 fps motion (frames, 21 joints) at its wrists: the mean speed
// over the mean speed of the same motion at every fifth frame, and the 20 Hz line
// (eval/motion_metrics.hpp: about 1 or below where there is none).
struct Smoothness {
  double speed_ratio = 0, line_20hz = 0;
};
Smoothness smoothness(const std::vector<float>& positions, int frames) {
  eval::Windows w100;
  w100.count = 1;
  w100.T = frames;
  w100.values = 63;
  w100.fps = 100;
  w100.x = positions;
  eval::Windows w20 = w100;
  w20.T = (frames + 4) / 5;
  w20.fps = 20;
  w20.x.clear();
  for (int t = 0; t < w20.T; ++t)
    w20.x.insert(w20.x.end(), positions.begin() + long(size_t(5 * t) * 63), positions.begin() + long(size_t(5 * t + 1) * 63));
  Smoothness s;
  double v100 = 0, v20 = 0;
  for (const char* name : {"left_wrist", "right_wrist"}) {
    const int j = config::model_joint(name);
    for (double v : eval::joint_speeds(w100, j)) v100 += v / (frames - 1);
    for (double v : eval::joint_speeds(w20, j)) v20 += v / (w20.T - 1);
    s.line_20hz = std::max(s.line_20hz, eval::spectral_line(w100, j, 20.0));
  }
  s.speed_ratio = v100 / v20;
  return s;
}

// One smooth motion at 100 fps: the wrists move no faster than the same file at every fifth
// frame says (<= 1.1x) and their velocity holds no 20 Hz line. The output of five offset streams
// interleaved into one 100 fps file (what generate wrote before) fails the first, on the same
// model and speech (about 3.8x; this untrained model's streams differ at random, so their
// interleaving is broadband; a trained model's streams sit apart and make the line, which
// eval_test's spectral-line case covers).
TEST_F(GenerateTest, OneSmoothMotionAtOneHundredFramesASecond) {
  Context& ctx = test_context();
  eval::Model m = eval::load_model(ctx, model_path());
  for (const char* clip : {"0870.wav", "0880.wav"}) {
    const eval::Generated g = eval::generate_motion(ctx, m, kSpeech + clip, {});
    const Smoothness s = smoothness(g.positions, g.frames);
    std::cout << "  " << clip << ": 100 fps / 20 fps wrist speed " << s.speed_ratio << ", 20 Hz line " << s.line_20hz << "\n";
    EXPECT_LE(s.speed_ratio, 1.1) << clip;
    EXPECT_LT(s.line_20hz, 2.0) << clip;

    // The five offsets' streams (offset k: 100 fps frames k, k + 5, ...), interleaved.
    const data::SpeechFeatures f = data::extract_features(data::load_speech(kSpeech + clip, 16000), m.config.features);
    std::vector<std::vector<float>> shifted(5);
    for (int k = 0; k < 5; ++k) shifted[size_t(k)].assign(f.values.begin() + long(size_t(k) * 27), f.values.end());
    const auto streams = eval::generate_streams(ctx, *m.generator, m.normalisation,
                                                 {&shifted[0], &shifted[1], &shifted[2], &shifted[3], &shifted[4]},
                                                 m.config.speech_frames);
    const int T = int(streams[4].size() / 63);
    std::vector<float> interleaved;
    for (int t = 0; t < T; ++t)
      for (int k = 0; k < 5; ++k)
        interleaved.insert(interleaved.end(), streams[size_t(k)].begin() + long(size_t(t) * 63),
                           streams[size_t(k)].begin() + long(size_t(t + 1) * 63));
    const Smoothness bad = smoothness(interleaved, 5 * T);
    std::cout << "  " << clip << " interleaved: " << bad.speed_ratio << ", 20 Hz line " << bad.line_20hz << "\n";
    EXPECT_GT(bad.speed_ratio, 1.1) << "the measure tells an interleaved output";
  }
}

// A 10-minute recording in one pass; its first 50 s are those of a 50 s recording (up to the
// features' last frames before the cut, which see the cut, and the interpolation's one frame of
// lookahead), since nothing is windowed.
TEST_F(GenerateTest, TenMinutesInOnePassWithoutSeams) {
  Context& ctx = test_context();
  eval::Model m = eval::load_model(ctx, model_path());
  std::vector<float> clip = data::load_speech(kSpeech + "0870.wav", 16000).samples, ten;
  while (ten.size() < size_t(600 * 16000)) ten.insert(ten.end(), clip.begin(), clip.end());
  ten.resize(size_t(600 * 16000));
  write_wav(dir.file("ten.wav"), ten, 16000);
  write_wav(dir.file("fifty.wav"), std::vector<float>(ten.begin(), ten.begin() + 50 * 16000), 16000);
  const eval::Generated a = eval::generate_motion(ctx, m, dir.file("ten.wav"), {});
  const eval::Generated b = eval::generate_motion(ctx, m, dir.file("fifty.wav"), {});
  EXPECT_EQ(a.frames, 59996);  // 12,000 frames at 20 fps, the last at 100 fps frame 59,995
  EXPECT_EQ(b.frames, 4996);
  double worst = 0;
  for (size_t i = 0; i < size_t(4900) * 63; ++i) worst = std::max(worst, double(std::abs(a.positions[i] - b.positions[i])));
  EXPECT_LT(worst, 1e-3) << "cm over the first 49 s";
  for (float v : a.positions) ASSERT_TRUE(std::isfinite(v));
}

TEST_F(GenerateTest, EveryFormatReadsBack) {
  Context& ctx = test_context();
  eval::Model m = eval::load_model(ctx, model_path());
  const eval::Generated g = eval::generate_motion(ctx, m, kSpeech + "0880.wav", {});
  const std::vector<std::string> names(config::model_joint_names().begin(), config::model_joint_names().end());
  // The point BVH, through assimp and our forward kinematics: each joint where it was written.
  data::write_motion(dir.file("p.bvh"), data::motion_format("points-bvh", "p.bvh"), names, g.positions, g.frames, g.fps);
  const data::MotionClip clip = data::import_motion(dir.file("p.bvh"));
  ASSERT_EQ(clip.frames, g.frames);
  EXPECT_NEAR(clip.fps, 100.0, 1e-4);  // the Frame Time as assimp reads it (float)
  double worst = 0;
  for (int f = 0; f < g.frames; f += 7)
    for (int j = 0; j < 21; ++j) {
      const auto p = clip.at(f, clip.skeleton.find(names[size_t(j)]));
      for (int c = 0; c < 3; ++c) worst = std::max(worst, double(std::abs(p[size_t(c)] - g.positions[(size_t(f) * 21 + j) * 3 + c])));
    }
  EXPECT_LT(worst, 1e-3) << "cm";
  // The rotation BVH (the default for .bvh): the generator's bones vary in length, which a rig
  // cannot; every bone keeps its direction exactly and one length over the frames.
  data::MotionMeta rig;
  rig.parents = config::model_joint_parents();
  data::write_motion(dir.file("g.bvh"), data::motion_format("", "g.bvh"), names, g.positions, g.frames, g.fps, rig);
  const data::MotionClip r = data::import_motion(dir.file("g.bvh"));
  ASSERT_EQ(r.frames, g.frames);
  double worst_angle = 0, worst_length = 0;
  std::vector<double> length0(21, -1);
  for (int f = 0; f < g.frames; f += 7)
    for (int j = 0; j < 21; ++j) {
      const int parent = rig.parents[size_t(j)];
      const auto a = r.at(f, r.skeleton.find(names[size_t(j)]));
      const std::array<float, 3> b = parent < 0 ? std::array<float, 3>{0, 0, 0} : r.at(f, r.skeleton.find(names[size_t(parent)]));
      double file[3], gen[3], nf = 0, ng = 0, d = 0;
      for (int c = 0; c < 3; ++c) {
        file[c] = a[size_t(c)] - b[size_t(c)];
        gen[c] = g.positions[(size_t(f) * 21 + size_t(j)) * 3 + size_t(c)] -
                 (parent < 0 ? 0.0 : g.positions[(size_t(f) * 21 + size_t(parent)) * 3 + size_t(c)]);
        nf += file[c] * file[c];
        ng += gen[c] * gen[c];
        d += file[c] * gen[c];
      }
      nf = std::sqrt(nf);
      ng = std::sqrt(ng);
      if (ng < 0.5) continue;  // a bone shorter than 5 mm has no direction to speak of
      worst_angle = std::max(worst_angle, std::acos(std::clamp(d / (nf * ng), -1.0, 1.0)));
      if (length0[size_t(j)] < 0) length0[size_t(j)] = nf;
      worst_length = std::max(worst_length, std::abs(nf - length0[size_t(j)]));
    }
  EXPECT_LT(worst_angle, 1e-3) << "rad, a bone's direction against the generated one";
  EXPECT_LT(worst_length, 1e-3) << "cm, a bone's length over the frames";
  // JSON: frame rate, unit, joint names, values.
  data::MotionMeta meta;
  meta.parents = config::model_joint_parents();
  data::write_motion(dir.file("g.json"), data::MotionFormat::Json, names, g.positions, g.frames, g.fps, meta);
  std::ifstream jin(dir.file("g.json"));
  const nlohmann::json j = nlohmann::json::parse(jin);
  EXPECT_EQ(j.at("fps").get<double>(), 100.0);
  EXPECT_EQ(j.at("unit"), "cm");
  EXPECT_EQ(j.at("up_axis"), "y");
  EXPECT_EQ(j.at("joints").size(), 21u);
  EXPECT_EQ(j.at("joints")[7], "left_wrist");
  // Parents: the wrist's is the elbow, a fingertip's its wrist, the spine's the root (-1).
  ASSERT_EQ(j.at("parents").size(), 21u);
  EXPECT_EQ(j.at("parents")[7], 6);
  EXPECT_EQ(j.at("parents")[20], 15);
  EXPECT_EQ(j.at("parents")[13], 2) << "right_shoulder on spine2";
  EXPECT_EQ(j.at("parents")[0], -1);
  ASSERT_EQ(j.at("positions").size(), size_t(g.frames));
  EXPECT_NEAR(j.at("positions")[10][5].get<double>(), g.positions[10 * 63 + 5], 1e-5);
  // CSV: the header names x, y, z of each joint; row f holds frame f at time f / fps.
  data::write_motion(dir.file("g.csv"), data::MotionFormat::Csv, names, g.positions, g.frames, g.fps, meta);
  std::ifstream cin(dir.file("g.csv"));
  std::string about, parents, header, row;
  std::getline(cin, about);
  std::getline(cin, parents);
  EXPECT_EQ(about, "# gesturecl motion: 21 joints, x y z positions in cm, 100 fps, y up, the root (hips) locked at the origin");
  EXPECT_EQ(parents.rfind("# parents (-1: the root): spine=-1 spine1=spine spine2=spine1 neck=spine2 head=neck "
                          "left_shoulder=spine2 left_elbow=left_shoulder left_wrist=left_elbow left_thumb_tip=left_wrist", 0), 0u)
      << parents;
  std::getline(cin, header);
  EXPECT_EQ(header.rfind("frame,time,spine_x,spine_y,spine_z,spine1_x", 0), 0u) << header;
  for (int f = 0; f <= 3; ++f) std::getline(cin, row);
  EXPECT_EQ(row.rfind("3,0.03,", 0), 0u) << row;
  // NPY: numpy reads the records (joint names as fields, time in seconds), where it is present.
  data::write_motion(dir.file("g.npy"), data::MotionFormat::Npy, names, g.positions, g.frames, g.fps);
  if (std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0) {
    const std::string cmd = "/usr/bin/python3 -c \"import numpy as np; a = np.load('" + dir.file("g.npy") +
                            "'); assert a.shape == (" + std::to_string(g.frames) + ",), a.shape; "
                            "assert abs(a['time'][1] - 0.01) < 1e-7; "
                            "assert abs(a['left_wrist'][10][2] - (" + std::to_string(g.positions[(10 * 21 + 7) * 3 + 2]) +
                            ")) < 1e-4; assert len(a.dtype.names) == 22\"";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  // Read back (what the viewer reads): the same names, frames, rate and positions, bit for bit
  // (CSV's and JSON's 9 digits hold a float exactly).
  for (const auto& [file, format] : {std::pair<std::string, data::MotionFormat>{"g.csv", data::MotionFormat::Csv},
                                     {"g.json", data::MotionFormat::Json}, {"g.npy", data::MotionFormat::Npy}}) {
    const data::MotionFile m = data::read_motion(dir.file(file), format);
    EXPECT_EQ(m.joints, names) << file;
    EXPECT_EQ(m.frames, g.frames) << file;
    EXPECT_NEAR(m.fps, 100.0, 1e-3) << file;
    EXPECT_EQ(m.positions, g.positions) << file;
  }
  // genea-npy: a plain (frames, 63) float32 array, as the GENEA numerical evaluation loads it.
  data::write_motion(dir.file("g_genea.npy"), data::motion_format("genea-npy", "g_genea.npy"), names, g.positions,
                     g.frames, g.fps);
  if (std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0) {
    const std::string cmd = "/usr/bin/python3 -c \"import numpy as np; a = np.load('" + dir.file("g_genea.npy") +
                            "'); assert a.shape == (" + std::to_string(g.frames) + ", 63) and a.dtype == np.float32, a.shape; "
                            "assert abs(a[10][7 * 3 + 2] - (" + std::to_string(g.positions[(10 * 21 + 7) * 3 + 2]) + ")) < 1e-4\"";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  EXPECT_THROW(data::motion_format("", "g.fbx"), data::DataError);
}

// Bad positions files are refused naming the file, the place and the problem.
TEST(MotionFiles, BadPositionFilesAreRefusedWithThePlace) {
  testing::ScratchDir dir("gesturecl_bad_motion");
  const std::vector<std::string> names = {"a", "b"};
  std::vector<float> p(3 * 2 * 3);
  for (size_t i = 0; i < p.size(); ++i) p[i] = float(i);
  data::write_motion(dir.file("m.csv"), data::MotionFormat::Csv, names, p, 3, 100.0);
  data::write_motion(dir.file("m.npy"), data::MotionFormat::Npy, names, p, 3, 100.0);
  std::ifstream in(dir.file("m.csv"));
  const std::string good((std::istreambuf_iterator<char>(in)), {});
  const auto csv = [&](const std::string& text, std::initializer_list<std::string> parts) {
    std::ofstream(dir.file("bad.csv"), std::ios::trunc) << text;
    testing::expect_refusal<data::DataError>([&] { data::read_motion(dir.file("bad.csv"), data::MotionFormat::Csv); }, parts);
  };
  std::string short_row = good;
  short_row.erase(short_row.rfind(','));  // the last row loses its last value
  csv(short_row, {dir.file("bad.csv") + ":5: 7 values, the header has 8"});
  std::string nan = good;
  nan.replace(nan.rfind(',') + 1, std::string::npos, "nan\n");
  csv(nan, {":5: column 8", "'nan' is not finite"});
  csv("frame,time,a_x,a_y\n", {":1: the header is not frame,time,<joint>_x"});
  csv("# a comment only\n", {"no header line"});
  csv("frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,0,1,2,3\n", {"time of frame 1 does not advance"});
  const auto json = [&](const std::string& text, const std::string& part) {
    std::ofstream(dir.file("bad.json"), std::ios::trunc) << text;
    testing::expect_refusal<data::DataError>([&] { data::read_motion(dir.file("bad.json"), data::MotionFormat::Json); },
                                             {dir.file("bad.json"), part});
  };
  json("[1, 2]", "not a JSON object");
  json("{\"fps\": 100, \"joints\": [\"a\"], \"positions\": [[1, 2]]}", "positions[0] is not a list of 3 numbers");
  json("{\"fps\": 0, \"joints\": [\"a\"], \"positions\": [[1, 2, 3]]}", "'fps' must be a number from 1 to 10000");
  json("{\"fps\": 100, \"joints\": [\"a\"], \"positions\": [[1, \"x\", 3]]}", "positions[0][1] is not a number");
  json("{\"fps\": 100, \"joints\": [\"a\"], \"positions\": [[1, 2, 3]], \"frames\": 2}", "'frames' says 2");
  json("{\"fps\": 100, \"joints\": [\"a\"], \"positions\": [[1, 2, 3]", "not JSON");
  // NPY: a truncated file, and another magic.
  std::ifstream nin(dir.file("m.npy"), std::ios::binary);
  std::string npy((std::istreambuf_iterator<char>(nin)), {});
  std::ofstream(dir.file("cut.npy"), std::ios::binary) << npy.substr(0, npy.size() - 5);
  testing::expect_refusal<data::DataError>([&] { data::read_motion(dir.file("cut.npy"), data::MotionFormat::Npy); },
                                           {dir.file("cut.npy"), "bytes of records, 3 records of 28 need 84"});
  std::ofstream(dir.file("text.npy")) << "frame,time\n";
  testing::expect_refusal<data::DataError>([&] { data::read_motion(dir.file("text.npy"), data::MotionFormat::Npy); },
                                           {"not a NumPy file"});
  EXPECT_EQ(data::read_motion(dir.file("m.npy"), data::MotionFormat::Npy).positions, p);
}

TEST_F(GenerateTest, BadInputIsRefusedWithTheFileAndTheProblem) {
  Context& ctx = test_context();
  eval::Model m = eval::load_model(ctx, model_path());
  const auto refused = [&](const std::string& speech, std::initializer_list<std::string> parts) {
    expect_refusal<std::exception>([&] { eval::generate_motion(ctx, m, speech, {}); }, parts);
  };
  { std::ofstream(dir.file("text.wav")) << "not audio"; }
  refused(dir.file("text.wav"), {dir.file("text.wav"), "cannot read as audio"});
  write_wav(dir.file("short.wav"), std::vector<float>(1600, 0.1f), 16000);
  refused(dir.file("short.wav"), {dir.file("short.wav"), "0.1", "at least 1 s"});
  write_wav(dir.file("silent.wav"), std::vector<float>(32000, 0.0f), 16000);
  refused(dir.file("silent.wav"), {dir.file("silent.wav"), "silent"});
  const data::Audio phone = data::resample(data::load_speech(kSpeech + "0870.wav", 16000), 8000);
  write_wav(dir.file("phone.wav"), phone.samples, 8000);
  refused(dir.file("phone.wav"), {dir.file("phone.wav"), "8000 Hz", "--allow-narrowband"});
  eval::GenerateOptions allow;
  allow.allow_narrowband = true;
  EXPECT_EQ(eval::generate_motion(ctx, m, dir.file("phone.wav"), allow).warnings.size(), 1u);

  // Models: no generator, no normalisation, a normalisation of another size, no file.
  const auto bad_model = [&](const std::string& path, std::initializer_list<std::string> parts) {
    expect_refusal<std::exception>([&] { eval::load_model(ctx, path); }, parts);
  };
  save_model(dir.file("nogen.safetensors"), data::normalisation_json(some_normalisation()), false);
  bad_model(dir.file("nogen.safetensors"), {"nogen.safetensors", "generator"});
  save_model(dir.file("nonorm.safetensors"), "{}");
  bad_model(dir.file("nonorm.safetensors"), {dir.file("nonorm.safetensors"), "holds no normalisation"});
  data::Normalisation small = some_normalisation();
  small.speech_mean.resize(26);
  small.speech_std.resize(26);
  save_model(dir.file("other.safetensors"), data::normalisation_json(small));
  bad_model(dir.file("other.safetensors"), {dir.file("other.safetensors"), "26 speech means, not 27"});
  bad_model(dir.file("none.safetensors"), {dir.file("none.safetensors"), "no such model"});
}

}  // namespace
}  // namespace gesturecl
