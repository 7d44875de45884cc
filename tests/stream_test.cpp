// Streaming generation (eval/stream.hpp, data/features.hpp FeatureStream, data/audio.hpp
// Resampler, data/audio_stream.hpp, data/motion_export.hpp MotionLineWriter): speech given in
// pieces of any size gives the frames the offline path gives for the whole recording, bit for
// bit, at every stage: the resampled samples, the features, the generator's frames at 20 and
// 100 fps (a paper-size generator, whose GRU input projection takes B's panels for a whole
// recording and the strided path for a piece); and a frame is handed out no later than its
// lookahead says.
#include <gtest/gtest.h>

#include <sndfile.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "config/model_skeleton.hpp"
#include "data/audio.hpp"
#include "data/audio_stream.hpp"
#include "data/dataset_cache.hpp"
#include "data/features.hpp"
#include "data/motion_export.hpp"
#include "eval/generate.hpp"
#include "eval/stream.hpp"
#include "io/atomic_file.hpp"
#include "nn/checkpoint.hpp"
#include "tests/network_test_util.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/test_files.hpp"

namespace gesturecl {
namespace {

namespace fs = std::filesystem;
using namespace testing;
const std::string kSpeech = "/usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-0870.wav";

// Piece sizes: one sample, a prime, one hop, a second, and more than the whole.
const std::vector<size_t> kPieces = {1, 997, 160, 16000, 10000000};

// A voice-like tone gliding between 100 and 220 Hz, on for about two thirds of each 0.8 s,
// over a little noise.
std::vector<float> tone_and_noise(size_t n, int rate) {
  std::vector<float> x(n);
  std::vector<double> noise = random_values(n, 11, -0.01, 0.01);
  double phase = 0;
  for (size_t i = 0; i < n; ++i) {
    const double t = double(i) / rate, f = 160 + 60 * std::sin(2 * M_PI * 0.7 * t);
    phase += 2 * M_PI * f / rate;
    const bool on = std::sin(2 * M_PI * 1.25 * t) > -0.5;
    x[i] = float((on ? 0.3 * std::sin(phase) + 0.1 * std::sin(2 * phase) : 0.0) + noise[i]);
  }
  return x;
}

// 16-bit PCM WAV of interleaved samples.
void write_wav(const std::string& path, const std::vector<float>& interleaved, int channels, int rate) {
  SF_INFO info{};
  info.channels = channels;
  info.samplerate = rate;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr) << path << ": " << sf_strerror(nullptr);
  sf_writef_float(f, interleaved.data(), sf_count_t(interleaved.size() / size_t(channels)));
  sf_close(f);
}

TEST(FeatureStream, PiecesOfAnySizeGiveTheFeaturesOfTheWhole) {
  config::FeatureConfig c;
  std::vector<std::vector<float>> signals = {tone_and_noise(16000 * 3 + 77, 16000), tone_and_noise(400, 16000)};
  if (fs::exists(kSpeech)) signals.push_back(data::load_speech(kSpeech, 16000).samples);
  for (const std::vector<float>& x : signals) {
    data::Audio a;
    a.sample_rate = 16000;
    a.samples = x;
    const data::SpeechFeatures whole = data::extract_features(a, c);
    for (size_t piece : kPieces) {
      SCOPED_TRACE("samples " + std::to_string(x.size()) + ", pieces of " + std::to_string(piece));
      data::FeatureStream s(c);
      std::vector<float> got;
      int frames = 0;
      for (size_t i = 0; i < x.size(); i += piece) {
        s.push(&x[i], std::min(piece, x.size() - i));
        frames += s.take(got);
        // Nothing final waits for more than the lookahead: every frame whose centre plus the
        // lookahead has arrived is out.
        const long arrived = long(std::min(x.size(), i + piece));
        const long late = arrived - data::FeatureStream::lookahead_samples(c);
        const long due = late < 0 ? 0 : late / c.hop + 1;
        EXPECT_GE(frames, std::max(0L, std::min(due, long(whole.frames)))) << "after " << arrived << " samples";
      }
      s.finish();
      frames += s.take(got);
      ASSERT_EQ(frames, whole.frames);
      EXPECT_TRUE(got == whole.values) << "the streamed features differ from the whole signal's";
    }
  }
}

// Offline F0 runs ranges of frames on several threads, each warmed up on aubio's buffer: the
// values of one detector over the whole signal, bit for bit (and so extract_features, which
// uses every core, equals FeatureStream above).
TEST(FeatureStream, PitchOnSeveralThreadsIsThePitchOnOne) {
  config::FeatureConfig c;
  const std::vector<float> x = tone_and_noise(16000 * 35 + 5, 16000);
  const int frames = data::analysis_frames(long(x.size()), c);
  const std::vector<float> one = data::pitch(x, c, frames, 1);
  int voiced = 0;
  for (float v : one) voiced += v > 0;
  EXPECT_GT(voiced, frames / 3) << "the tone is voiced most of the time";
  for (int threads : {2, 3}) EXPECT_TRUE(data::pitch(x, c, frames, threads) == one) << threads << " threads";
}

TEST(FeatureStream, LookaheadIsTheCleaningsAndAubiosWindow) {
  config::FeatureConfig c;  // octave_window 25 frames of 160, 3/4 of a 1024 buffer
  EXPECT_EQ(data::FeatureStream::lookahead_samples(c), 25 * 160 + 768);
  c.octave_window = 0;
  c.min_voiced_frames = 1;
  EXPECT_EQ(data::FeatureStream::lookahead_samples(c), 768);
}

TEST(Resampler, PiecesOfAnySizeGiveTheSamplesOfTheWhole) {
  for (int rate : {8000, 22050, 44100, 48000}) {
    data::Audio a;
    a.sample_rate = rate;
    a.samples = tone_and_noise(size_t(rate) * 2 + 13, rate);
    const std::vector<float> whole = data::resample(a, 16000).samples;
    EXPECT_NEAR(double(whole.size()), (2.0 + 13.0 / rate) * 16000, 2.0) << rate;
    for (size_t piece : kPieces) {
      data::Resampler r(rate, 16000);
      std::vector<float> got;
      for (size_t i = 0; i < a.samples.size(); i += piece) r.push(&a.samples[i], std::min(piece, a.samples.size() - i), got);
      r.finish(got);
      EXPECT_TRUE(got == whole) << rate << " Hz in pieces of " << piece << ": " << got.size() << " samples, whole "
                                << whole.size();
    }
  }
  EXPECT_THROW(data::Resampler(1000, 300000), data::DataError);
}

// A WAV file read as a stream (what generate --stream reads from a pipe) gives read_audio +
// resample's samples; raw PCM with its layout stated gives the same.
TEST(AudioStream, AStreamGivesTheFilesSamples) {
  ScratchDir dir("gesturecl_stream");
  const std::vector<float> x = tone_and_noise(22050 * 2, 22050);
  const std::string wav = dir.file("x.wav");
  std::vector<float> stereo;
  for (size_t i = 0; i < x.size(); ++i) {
    stereo.push_back(x[i]);
    stereo.push_back(0.5f * x[(i * 7) % x.size()]);
  }
  write_wav(wav, stereo, 2, 22050);
  const std::vector<float> whole = data::load_speech(wav, 16000).samples;
  for (size_t piece : {size_t(1), size_t(441), size_t(100000)}) {
    data::AudioStream s(wav, std::nullopt, 16000);
    EXPECT_EQ(s.source_rate(), 22050);
    EXPECT_EQ(s.channels(), 2);
    std::vector<float> got;
    while (s.read(piece, got)) {
    }
    EXPECT_TRUE(got == whole) << "pieces of " << piece;
    EXPECT_EQ(s.source_frames(), long(x.size()));
  }
  // The same samples as raw PCM: skip the 44-byte header libsndfile writes for PCM WAV.
  std::ifstream in(wav, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(bytes.compare(36, 4, "data"), 0) << "a plain 44-byte header";
  io::write_file_atomic(dir.file("x.raw"), bytes.substr(44));
  data::AudioStream raw(dir.file("x.raw"), data::RawPcm{data::RawPcm::S16, 22050, 2}, 16000);
  std::vector<float> got;
  while (raw.read(1000, got)) {
  }
  EXPECT_TRUE(got == whole) << "raw s16le";
  io::write_file_atomic(dir.file("junk.wav"), "this is not audio at all, and no header either");
  EXPECT_THROW(data::AudioStream(dir.file("junk.wav"), std::nullopt, 16000), data::DataError);
  EXPECT_THROW(data::AudioStream(dir.file("x.raw"), data::RawPcm{data::RawPcm::S16, 50, 1}, 16000), data::DataError);
}

// A paper-size generator (dense 256, GRU 256) with the paper config's speech window.
class StreamGeneration : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kSpeech)) GTEST_SKIP() << "needs pocketsphinx-testdata";
    const std::string config = "[model]\nframes = 20\n";
    const config::Config c = config::parse_config(config, "stream_test.toml");
    ASSERT_EQ(c.networks.generator.gru, 256);
    nn::Networks nets(test_context(), c.networks);
    nets.init(3);
    nn::CheckpointInfo info = checkpoint_info(config, "adversarial", 0);
    data::Normalisation z;
    z.speech_mean = to_float(random_values(27, 1, -5.0, 5.0));
    z.speech_std = to_float(random_values(27, 2, 0.5, 20.0));
    z.motion_mean = to_float(random_values(63, 3, -30.0, 30.0));
    z.motion_std = to_float(random_values(63, 4, 1.0, 10.0));
    info.normalisation = data::normalisation_json(z);
    nn::save_checkpoint(dir.file("model.safetensors"), {&nets.generator, &nets.phase_classifier}, info);
  }
  ScratchDir dir{"gesturecl_stream_gen"};
};

TEST_F(StreamGeneration, PiecesGiveTheFramesOfOfflineGeneration) {
  Context& ctx = test_context();
  eval::Model m = eval::load_model(ctx, dir.file("model.safetensors"));
  // 7.1 s of speech, and 14 s of a voiced tone at 22.05 kHz (280 stream frames: offline, the
  // dense layers' products take another path past 256 rows, which inference must not let
  // change a frame's bits).
  const std::string tone = dir.file("tone.wav");
  write_wav(tone, tone_and_noise(22050 * 14, 22050), 1, 22050);
  for (const std::string& file : {kSpeech, tone}) {
    const std::vector<float> speech = data::load_speech(file, 16000).samples;
    for (int fps : {100, 20}) {
      eval::GenerateOptions o;
      o.fps = fps;
      const eval::Generated offline = eval::generate_motion(ctx, m, file, o);
      ASSERT_GE(offline.frames / (fps / 20), nn::Gemm::kPanelMinRows) << "the whole recording takes the panels";
      for (size_t piece : {size_t(160), size_t(997), size_t(40000)}) {
        SCOPED_TRACE(file + ", " + std::to_string(fps) + " fps, pieces of " + std::to_string(piece));
        eval::GenerationStream s(ctx, m, fps, "speech");
        std::vector<float> got;
        const long lookahead = long(s.lookahead_seconds() * 16000 + 0.5);
        for (size_t i = 0; i < speech.size(); i += piece) {
          s.push(&speech[i], std::min(piece, speech.size() - i));
          s.take(got);
          const long arrived = long(std::min(speech.size(), i + piece));
          // Every frame whose instant plus the lookahead has arrived is out.
          const long late = arrived - lookahead;
          const long due = late < 0 ? 0 : long(std::floor(double(late) / 16000 * fps)) + 1;
          EXPECT_GE(s.frames_out(), std::min<long>(due, offline.frames)) << "after " << arrived << " samples";
        }
        s.finish();
        s.take(got);
        ASSERT_EQ(s.frames_out(), offline.frames);
        EXPECT_TRUE(got == offline.positions) << "streamed frames differ from offline generation's";
      }
    }
  }
}

TEST(MotionLineWriter, FramesWrittenAsTheyComeAreTheFilesBytes) {
  ScratchDir dir("gesturecl_lines");
  const std::vector<std::string> names(config::model_joint_names().begin(), config::model_joint_names().end());
  const int frames = 7;
  const std::vector<float> p = to_float(random_values(size_t(frames) * 63, 5, -50.0, 50.0));
  data::MotionMeta meta;
  meta.parents = config::model_joint_parents();
  for (data::MotionFormat f : {data::MotionFormat::Csv, data::MotionFormat::JsonLines}) {
    const std::string path = dir.file(std::string("m.") + data::motion_format_name(f));
    data::write_motion(path, f, names, p, frames, 100, meta);
    std::ostringstream o;
    data::MotionLineWriter w(o, f, names, 100, meta);
    w.rows(p.data(), 3);
    w.rows(p.data() + 3 * 63, 4);
    EXPECT_EQ(o.str(), io::read_small_file(path, "a motion file")) << data::motion_format_name(f);
    const data::MotionFile back = data::read_motion(path, f);
    EXPECT_EQ(back.frames, frames);
    EXPECT_EQ(back.joints, names);
    EXPECT_NEAR(back.fps, 100, 1e-6);
    for (size_t i = 0; i < p.size(); ++i) ASSERT_NEAR(back.positions[i], p[i], 1e-5 * std::abs(p[i]) + 1e-6) << i;
  }
  // JSON lines out of order or short are refused naming the line.
  io::write_file_atomic(dir.file("bad.jsonl"), "{\"fps\": 100, \"joints\": [\"a\"]}\n{\"frame\": 1, \"positions\": [1, 2, 3]}\n");
  try {
    data::read_motion(dir.file("bad.jsonl"), data::MotionFormat::JsonLines);
    FAIL() << "a frame out of order was read";
  } catch (const data::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl:2: 'frame' must be 0"), std::string::npos) << e.what();
  }
  io::write_file_atomic(dir.file("short.jsonl"), "{\"fps\": 100, \"joints\": [\"a\"]}\n{\"frame\": 0, \"positions\": [1, 2]}\n");
  EXPECT_THROW(data::read_motion(dir.file("short.jsonl"), data::MotionFormat::JsonLines), data::DataError);
}

}  // namespace
}  // namespace gesturecl
