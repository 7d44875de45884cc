// Audio input and speech features (data/audio.hpp, data/features.hpp) on real speech: the
// LibriVox recordings of Debian's pocketsphinx-testdata. MFCCs against torchaudio configured
// identically (tests/data/torchaudio_mfcc.py; correlation >= 0.99 per coefficient); F0 against
// SPTK's RAPT (`sptk pitch -a 0`; within 5 % on >= 90 % of the frames both call voiced), and
// against Praat beside RAPT on all of pocketsphinx-testdata's and alsa-utils' speech (the pitch
// targets); the rows' timing on pitch steps; the octave clean-up. And the audio reader's
// handling of stereo, resampling and bad files. The same MFCC and F0 checks
// run on a generated take of the synthetic corpus (tests/synthetic_corpus.hpp). Skipped, with the reason,
// where a reference tool or the recordings are missing.
#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>

#include "data/features.hpp"
#include "tests/synthetic_corpus.hpp"
#include "tests/test_files.hpp"


namespace gesturecl {
namespace {

namespace fs = std::filesystem;
using data::Audio;
using config::FeatureConfig;

const char* kLibrivox = "/usr/share/pocketsphinx/test/data/librivox";

// The real recordings, then the synthetic corpus' takes (espeak-ng speech at 22050 Hz, which
// load_speech resamples to 16 kHz).
std::vector<std::string> recordings() {
  std::vector<std::string> files;
  if (fs::is_directory(kLibrivox))
    for (const auto& e : fs::directory_iterator(kLibrivox))
      if (e.path().extension() == ".wav") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  const std::string& synth = testing::synthetic_corpus();
  if (!synth.empty()) files.push_back(synth + "/synth_001.wav");
  return files;
}

using TempDir = testing::ScratchDir;

void write_f32(const std::string& path, const std::vector<float>& v) {
  std::ofstream o(path, std::ios::binary);
  o.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(float)));
}
std::vector<float> read_f32(const std::string& path) {
  std::ifstream i(path, std::ios::binary | std::ios::ate);
  std::vector<float> v(size_t(i.tellg()) / sizeof(float));
  i.seekg(0);
  i.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * sizeof(float)));
  return v;
}

bool has(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()) == 0; }

double correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = double(x.size());
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sx += x[i]; sy += y[i]; sxx += x[i] * x[i]; syy += y[i] * y[i]; sxy += x[i] * y[i];
  }
  const double cov = sxy / n - sx / n * sy / n;
  return cov / std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n));
}

void write_wav(const std::string& path, const std::vector<float>& interleaved, int channels, int rate,
               int format = SF_FORMAT_WAV | SF_FORMAT_PCM_16) {
  SF_INFO info{};
  info.channels = channels;
  info.samplerate = rate;
  info.format = format;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr) << sf_strerror(nullptr);
  sf_writef_float(f, interleaved.data(), sf_count_t(interleaved.size() / channels));
  sf_close(f);
}

TEST(Features, MfccMatchesTorchaudio) {
  if (recordings().empty()) GTEST_SKIP() << kLibrivox << " is missing (Debian pocketsphinx-testdata)";
  if (!has("/usr/bin/python3 -c 'import torchaudio'")) GTEST_SKIP() << "python3-torchaudio is not installed for /usr/bin/python3";
  TempDir dir("gesturecl_features");
  const FeatureConfig c;
  for (const std::string& wav : recordings()) {
    SCOPED_TRACE(wav);
    const Audio a = data::load_speech(wav, c.sample_rate);
    int frames = 0;
    const std::vector<float> ours = data::mfcc(a.samples, c, frames);
    write_f32(dir.file("x.f32"), a.samples);
    const std::string cmd = "/usr/bin/python3 " GESTURECL_SOURCE_DIR "/tests/data/torchaudio_mfcc.py " +
                            dir.file("x.f32") + " " + dir.file("t.f32") + " " + std::to_string(c.sample_rate) + " " +
                            std::to_string(c.window) + " " + std::to_string(c.hop) + " " + std::to_string(c.fft_size) +
                            " " + std::to_string(c.mel_filters) + " " + std::to_string(c.coefficients) + " " +
                            std::to_string(c.lifter) + " " + std::to_string(c.mel_low) + " " +
                            std::to_string(c.mel_high) + " " + std::to_string(c.preemphasis);
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const std::vector<float> ref = read_f32(dir.file("t.f32"));
    ASSERT_EQ(ref.size(), ours.size()) << "frame counts differ";
    double worst = 1;
    for (int k = 0; k < c.coefficients; ++k) {
      std::vector<double> x, y;
      for (int t = 0; t < frames; ++t) {
        x.push_back(ours[size_t(t) * c.coefficients + k]);
        y.push_back(ref[size_t(t) * c.coefficients + k]);
      }
      const double r = correlation(x, y);
      worst = std::min(worst, r);
      EXPECT_GE(r, 0.99) << "coefficient " << k;
    }
    std::cout << fs::path(wav).filename().string() << ": " << frames << " frames, lowest MFCC correlation "
              << std::setprecision(7) << worst << "\n";
  }
}

// Real speech of several speakers for the F0 references: the LibriVox reader and the "cards"
// speaker of pocketsphinx-testdata, its four headerless 16-bit 16 kHz recordings, and the female
// voice of alsa-utils' speaker-test clips (48 kHz, resampled). Returns (name, audio at 16 kHz).
std::vector<std::pair<std::string, Audio>> real_speech() {
  std::vector<std::pair<std::string, Audio>> out;
  const auto add_dir = [&](const std::string& dir, const std::string& prefix) {
    if (!fs::is_directory(dir)) return;
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".wav" && e.path().stem().string().rfind(prefix, 0) == 0) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) out.emplace_back(f, data::load_speech(f, 16000));
  };
  add_dir(kLibrivox, "");
  add_dir("/usr/share/pocketsphinx/test/data/cards", "");
  for (const char* raw : {"goforward.raw", "numbers.raw", "something.raw", "tidigits/dhd.2934z.raw"}) {
    const std::string path = std::string("/usr/share/pocketsphinx/test/data/") + raw;
    std::ifstream in(path, std::ios::binary);
    if (!in) continue;
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    Audio a;
    a.sample_rate = 16000;
    for (size_t i = 0; i + 1 < bytes.size(); i += 2) {
      const int16_t v = int16_t(uint16_t(uint8_t(bytes[i])) | uint16_t(uint8_t(bytes[i + 1])) << 8);
      a.samples.push_back(v / 32768.0f);
    }
    out.emplace_back(path, a);
  }
  for (const char* side : {"Front", "Rear", "Side"}) add_dir("/usr/share/sounds/alsa", side);
  return out;
}

// RAPT (`sptk pitch -a 0`) over 16-bit sample values. Its row t is centred at (t + 1) * hop,
// one frame after ours (measured against Praat: voicing agreement 96.3 % so aligned, 95.3 %
// at t * hop), so the result is shifted to our rows.
std::vector<float> rapt_f0(const TempDir& dir, const Audio& a, const FeatureConfig& c) {
  std::vector<float> scaled(a.samples);
  for (float& v : scaled) v *= 32768.0f;
  write_f32(dir.file("x.f32"), scaled);
  const std::string cmd = "sptk pitch -a 0 -s " + std::to_string(c.sample_rate / 1000) + " -p " + std::to_string(c.hop) +
                          " -L " + std::to_string(int(c.f0_min)) + " -H " + std::to_string(int(c.f0_max)) +
                          " -o 1 < " + dir.file("x.f32") + " > " + dir.file("p.f32");
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::vector<float> rapt = read_f32(dir.file("p.f32"));
  rapt.insert(rapt.begin(), 0.0f);
  return rapt;
}

// Praat's pitch at t * 10 ms (tests/data/praat_pitch.praat).
std::vector<float> praat_f0(const TempDir& dir, const Audio& a, const FeatureConfig& c) {
  write_wav(dir.file("x.wav"), a.samples, 1, a.sample_rate);
  const std::string cmd = "praat_nogui --run " GESTURECL_SOURCE_DIR "/tests/data/praat_pitch.praat " + dir.file("x.wav") +
                          " " + dir.file("praat.txt") + " " + std::to_string(int(c.f0_min)) + " " +
                          std::to_string(int(c.f0_max)) + " </dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::vector<float> v;
  std::ifstream in(dir.file("praat.txt"));
  for (float x; in >> x;) v.push_back(x);
  return v;
}

TEST(Features, F0MatchesSptkRapt) {
  if (recordings().empty()) GTEST_SKIP() << kLibrivox << " is missing (Debian pocketsphinx-testdata)";
  if (!has("command -v sptk")) GTEST_SKIP() << "SPTK is not installed (Debian sptk)";
  TempDir dir("gesturecl_features");
  const FeatureConfig c;
  for (const std::string& wav : recordings()) {
    SCOPED_TRACE(wav);
    const Audio a = data::load_speech(wav, c.sample_rate);
    const data::SpeechFeatures f = data::extract_features(a, c, wav);
    const std::vector<float> rapt = rapt_f0(dir, a, c);
    int both = 0, close = 0, ours_voiced = 0, rapt_voiced = 0;
    for (int t = 0; t < f.frames && t < int(rapt.size()); ++t) {
      const double o = f.f0(t), r = rapt[size_t(t)];
      ours_voiced += o > 0;
      rapt_voiced += r > 0;
      if (o > 0 && r > 0) {
        ++both;
        close += std::abs(o - r) <= 0.05 * r;
      }
    }
    ASSERT_GT(both, 50);
    EXPECT_GE(double(close) / both, 0.90);
    std::cout << fs::path(wav).filename().string() << ": " << both << " frames both voiced (ours " << ours_voiced
              << ", RAPT " << rapt_voiced << "), " << 100.0 * close / both << " % within 5 %\n";
  }
}

// The pitch target, on real speech of several speakers (male and female): against Praat, our
// gross F0 error rate (more than 20 % off) on the frames all three call voiced is within 1.5x
// RAPT's on the same frames, and our voiced/unvoiced decisions agree with Praat's on >= 93 %
// of the frames. aubio's plain YIN with its old settings (confidence 0.7, no clean-up) gave
// 0.38 % (10 frames) against RAPT's 0.00 %, and 90.2 % agreement.
TEST(Features, F0AgreesWithPraatAsWellAsRaptDoes) {
  if (!has("command -v sptk")) GTEST_SKIP() << "SPTK is not installed (Debian sptk)";
  if (!has("command -v praat_nogui")) GTEST_SKIP() << "Praat is not installed (Debian praat)";
  const auto speech = real_speech();
  if (speech.size() < 10) GTEST_SKIP() << "the recordings of pocketsphinx-testdata and alsa-utils are missing";
  TempDir dir("gesturecl_features");
  const FeatureConfig c;
  long frames = 0, all3 = 0, ours_gross = 0, rapt_gross = 0, ours_agree = 0, rapt_agree = 0;
  for (const auto& [name, a] : speech) {
    SCOPED_TRACE(name);
    const data::SpeechFeatures f = data::extract_features(a, c, name);
    const std::vector<float> rapt = rapt_f0(dir, a, c), praat = praat_f0(dir, a, c);
    const int T = std::min({f.frames, int(rapt.size()), int(praat.size())});
    ASSERT_GT(T, f.frames - 3) << "the references cover the recording";
    for (int t = 0; t < T; ++t) {
      const double o = f.f0(t), r = rapt[size_t(t)], p = praat[size_t(t)];
      ++frames;
      ours_agree += (o > 0) == (p > 0);
      rapt_agree += (r > 0) == (p > 0);
      if (o > 0 && r > 0 && p > 0) {
        ++all3;
        ours_gross += std::abs(o - p) > 0.2 * p;
        rapt_gross += std::abs(r - p) > 0.2 * p;
      }
    }
  }
  std::cout << speech.size() << " recordings, " << frames << " frames, " << all3 << " voiced by all three: gross error "
            << "against Praat ours " << ours_gross << " (" << 100.0 * ours_gross / all3 << " %), RAPT " << rapt_gross
            << " (" << 100.0 * rapt_gross / all3 << " %); voicing agreement with Praat ours "
            << 100.0 * ours_agree / frames << " %, RAPT " << 100.0 * rapt_agree / frames << " %\n";
  ASSERT_GT(all3, 1000);
  EXPECT_LE(double(ours_gross), 1.5 * double(rapt_gross) + (rapt_gross == 0 ? 1.0 : 0.0))
      << "gross errors against Praat: ours " << ours_gross << ", RAPT's " << rapt_gross
      << " (with RAPT at none, one frame is the resolution)";
  EXPECT_GE(double(ours_agree) / frames, 0.93);
}

// clean_pitch: a doubled stretch inside a voiced run comes back to the run's octave, a genuine
// glide and a short stretch at the same octave are kept, and too-short voiced runs go.
TEST(Features, CleanPitchFixesOctaveJumpsAndDropsBlips) {
  FeatureConfig c;
  std::vector<float> f0(120, 0.0f);
  for (int t = 10; t < 70; ++t) f0[size_t(t)] = 100.0f + 0.5f * (t - 10);  // a glide 100 -> 130 Hz
  for (int t = 30; t < 40; ++t) f0[size_t(t)] *= 2.0f;                     // 100 ms an octave up
  f0[80] = f0[81] = 150.0f;                                                // a 20 ms blip
  for (int t = 90; t < 110; ++t) f0[size_t(t)] = 200.0f;                   // a run of its own
  std::vector<float> fixed = f0;
  data::clean_pitch(fixed, c);
  for (int t = 10; t < 70; ++t) EXPECT_NEAR(fixed[size_t(t)], 100.0f + 0.5f * (t - 10), 1e-3) << "frame " << t;
  EXPECT_EQ(fixed[80], 0.0f);
  EXPECT_EQ(fixed[81], 0.0f);
  for (int t = 90; t < 110; ++t) EXPECT_EQ(fixed[size_t(t)], 200.0f) << "a separate run keeps its own octave";
  c.octave_window = 0;
  c.min_voiced_frames = 1;
  std::vector<float> untouched = f0;
  data::clean_pitch(untouched, c);
  EXPECT_EQ(untouched, f0) << "both switched off";
}

TEST(Features, FrameCountsAndLayout) {
  Audio a;
  a.sample_rate = 16000;
  a.samples.resize(16000);  // 1 s of a 200 Hz tone
  for (size_t i = 0; i < a.samples.size(); ++i) a.samples[i] = 0.3f * std::sin(2 * M_PI * 200 * i / 16000.0);
  const data::SpeechFeatures f = data::extract_features(a, FeatureConfig{});
  EXPECT_EQ(f.frames, 1 + (16000 - 1) / 160) << "a frame centred on every 10 ms inside the signal";
  EXPECT_EQ(f.mfcc, 26);
  EXPECT_EQ(f.values.size(), size_t(f.frames) * 27);
  EXPECT_FLOAT_EQ(f.fps, 100.0f);
  int near = 0;
  for (int t = 0; t < f.frames; ++t) near += std::abs(f.f0(t) - 200.0f) < 2.0f;
  EXPECT_GE(near, f.frames - 12) << "a steady 200 Hz tone";
  Audio silence = a;
  std::fill(silence.samples.begin(), silence.samples.end(), 0.0f);
  const data::SpeechFeatures s = data::extract_features(silence, FeatureConfig{});
  for (int t = 0; t < s.frames; ++t) EXPECT_EQ(s.f0(t), 0.0f) << "silence is unvoiced";
  Audio tiny = a;
  tiny.samples.resize(100);
  EXPECT_THROW(data::extract_features(tiny, FeatureConfig{}, "tiny.wav"), data::DataError);
  Audio wrong_rate = a;
  wrong_rate.sample_rate = 44100;
  EXPECT_THROW(data::extract_features(wrong_rate, FeatureConfig{}), data::DataError);
}

// F0 row t belongs to the instant t * hop as the MFCC rows do. YIN reacts to a rise in pitch
// late and to a fall early (it takes the first period that fits), so the test finds, for a
// step up (200 -> 300 Hz) and a step down (300 -> 200 Hz), the step time at which row 150 flips
// to the new pitch, and expects their mean within 5 ms of row 150's instant, 1.5 s. Measured:
// 1.4935 s and 1.5105 s, mean 1.502 s; before the frames were centred on t * hop, 1.512 s.
TEST(Features, F0RowsAreCentredOnTheirInstant) {
  const auto row150_reads_new = [](double from, double to, int step_sample) {
    Audio a;
    a.sample_rate = 16000;
    a.samples.resize(28000);
    double phase = 0;
    for (size_t i = 0; i < a.samples.size(); ++i) {
      phase += 2 * M_PI * (int(i) < step_sample ? from : to) / 16000.0;
      a.samples[i] = 0.3f * float(std::sin(phase));
    }
    const float f0 = data::extract_features(a, FeatureConfig{}).f0(150);
    return std::abs(f0 - to) < std::abs(f0 - from);
  };
  const auto flip_time = [&](double from, double to) {
    // The latest step (in 0.5 ms steps) that row 150 still sees as the new pitch.
    for (int s = 1540 * 16; s >= 1460 * 16; s -= 8)
      if (row150_reads_new(from, to, s)) return s / 16000.0;
    return 0.0;
  };
  const double up = flip_time(200, 300), down = flip_time(300, 200);
  std::cout << "row 150 flips for a step up at " << up << " s, down at " << down << " s\n";
  EXPECT_NEAR(0.5 * (up + down), 1.5, 0.005);
}

TEST(Audio, StereoIsMixedAndResampled) {
  TempDir dir("gesturecl_features");
  const int rate = 48000;
  std::vector<float> st(size_t(rate) * 2);  // 1 s: left 440 Hz, right silent
  for (int i = 0; i < rate; ++i) st[size_t(i) * 2] = 0.5f * std::sin(2 * M_PI * 440 * i / rate);
  write_wav(dir.file("st.wav"), st, 2, rate);
  const Audio a = data::read_audio(dir.file("st.wav"));
  ASSERT_EQ(a.sample_rate, rate);
  ASSERT_EQ(a.samples.size(), size_t(rate));
  for (int i = 0; i < 1000; ++i) EXPECT_NEAR(a.samples[size_t(i)], 0.25 * std::sin(2 * M_PI * 440 * i / rate), 1e-4);
  const Audio r = data::resample(a, 16000);
  EXPECT_NEAR(double(r.samples.size()), 16000.0, 2.0);
  int crossings = 0;
  for (size_t i = 1; i < r.samples.size(); ++i) crossings += (r.samples[i - 1] < 0) != (r.samples[i] < 0);
  EXPECT_NEAR(crossings, 880, 4) << "440 Hz survives resampling";
}

TEST(Audio, FlacReadsLikeWav) {
  TempDir dir("gesturecl_features");
  std::vector<float> tone(8000);
  for (size_t i = 0; i < tone.size(); ++i) tone[i] = 0.4f * std::sin(0.05 * i);
  write_wav(dir.file("a.flac"), tone, 1, 16000, SF_FORMAT_FLAC | SF_FORMAT_PCM_16);
  write_wav(dir.file("a.wav"), tone, 1, 16000);
  const Audio f = data::read_audio(dir.file("a.flac")), w = data::read_audio(dir.file("a.wav"));
  ASSERT_EQ(f.samples.size(), tone.size());
  EXPECT_EQ(f.samples, w.samples) << "the same 16-bit samples through either container";
  for (size_t i = 0; i < tone.size(); ++i) ASSERT_NEAR(f.samples[i], tone[i], 1.0 / 32768);
}

TEST(Audio, BadFilesAreRefusedWithTheirName) {
  TempDir dir("gesturecl_features");
  const auto expect_error = [](const std::string& path, const std::string& problem) {
    testing::expect_refusal<data::DataError>([&] { data::read_audio(path); }, {path, problem});
  };
  expect_error(dir.file("missing.wav"), "no such audio file");
  { std::ofstream(dir.file("text.wav")) << "this is not audio at all, just text"; }
  expect_error(dir.file("text.wav"), "cannot read as audio");
  std::vector<float> tone(16000);
  for (size_t i = 0; i < tone.size(); ++i) tone[i] = 0.5f * std::sin(0.1 * i);
  write_wav(dir.file("full.wav"), tone, 1, 16000);
  const auto size = fs::file_size(dir.file("full.wav"));
  fs::copy_file(dir.file("full.wav"), dir.file("cut.wav"));
  fs::resize_file(dir.file("cut.wav"), size / 2);
  expect_error(dir.file("cut.wav"), "truncated");
  EXPECT_EQ(data::read_audio(dir.file("full.wav")).samples.size(), tone.size());
  // A valid file whose path holds the words the truncation check looks for is read.
  fs::create_directories(dir.file("truncated, should be"));
  fs::copy_file(dir.file("full.wav"), dir.file("truncated, should be/Length mismatch truncated.wav"));
  EXPECT_EQ(data::read_audio(dir.file("truncated, should be/Length mismatch truncated.wav")).samples.size(), tone.size());
  // A float WAV with a NaN sample is refused with the sample's place, not read into the features.
  std::vector<float> bad = tone;
  bad[1234] = std::numeric_limits<float>::quiet_NaN();
  write_wav(dir.file("nan.wav"), bad, 1, 16000, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  expect_error(dir.file("nan.wav"), "sample 1234");
  expect_error(dir.file("nan.wav"), "not finite");
}

}  // namespace
}  // namespace gesturecl
