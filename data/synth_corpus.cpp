#include "data/synth_corpus.hpp"

#include <sndfile.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "data/synth_motion.hpp"
#include "data/synth_speech.hpp"

namespace gesturecl::data {

namespace fs = std::filesystem;

namespace {

void replace(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw DataError(path + ": cannot rename " + tmp + " over it: " + ec.message());
}

void write_wav(const std::string& path, const Audio& a) {
  const std::string tmp = path + ".tmp";
  SF_INFO info{};
  info.channels = 1;
  info.samplerate = a.sample_rate;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(tmp.c_str(), SFM_WRITE, &info);
  if (f == nullptr) throw DataError(tmp + ": cannot write: " + sf_strerror(nullptr));
  const sf_count_t n = sf_writef_float(f, a.samples.data(), sf_count_t(a.samples.size()));
  sf_close(f);
  if (n != sf_count_t(a.samples.size())) throw DataError(tmp + ": write failed");
  replace(tmp, path);
}

void write_tsv(const std::string& path, const std::vector<PhaseSegment>& phases) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream o(tmp);
    if (!o) throw DataError(tmp + ": cannot open for writing");
    o << "start\tend\tlabel\n" << std::fixed << std::setprecision(3);
    for (const PhaseSegment& p : phases) o << p.start << "\t" << p.end << "\t" << phase_name(p.phase) << "\n";
    if (!o) throw DataError(tmp + ": write failed");
  }
  replace(tmp, path);
}

}  // namespace

SynthSummary synthesize_corpus(const std::string& dir, const SynthOptions& o,
                               const std::function<void(const std::string&)>& progress) {
  if (!(o.minutes > 0) || !(o.take_seconds >= 5)) throw DataError("synth: need minutes > 0 and takes of at least 5 s");
  fs::create_directories(dir);
  const double total = o.minutes * 60.0;
  const int takes = std::max(1, static_cast<int>(std::ceil(total / o.take_seconds - 1e-9)));
  SynthSummary summary;
  for (int i = 0; i < takes; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    double seconds = std::min(o.take_seconds, total - i * o.take_seconds);
    seconds = std::max(seconds, 5.0);
    std::seed_seq seq{std::uint32_t(o.seed), std::uint32_t(o.seed >> 32), std::uint32_t(i)};
    std::mt19937_64 rng(seq);
    char name[32];
    std::snprintf(name, sizeof name, "synth_%03d", i + 1);
    const std::string stem = (fs::path(dir) / name).string();

    SynthSpeech speech = synthesize_speech(seconds, rng);
    speech.audio.samples.resize(size_t(seconds * speech.audio.sample_rate), 0.0f);  // the take's length exactly
    write_wav(stem + ".wav", speech.audio);
    const Audio s16 = resample(speech.audio, 16000);
    const SynthMotion motion = synthesize_motion(s16, seconds, rng);
    write_bvh(stem + ".bvh", motion.bvh);
    write_tsv(stem + ".tsv", motion.phases);

    int strokes = 0;
    for (const PhaseSegment& p : motion.phases) strokes += p.phase == Phase::Stroke;
    summary.takes += 1;
    summary.seconds += seconds;
    summary.strokes += strokes;
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::ostringstream line;
    line << "[" << i + 1 << "/" << takes << "] " << name << ": " << std::fixed << std::setprecision(1) << seconds
         << " s, " << speech.sentences.size() << " sentences, " << motion.peaks.size() << " prosodic peaks, "
         << strokes << " strokes (" << secs << " s)";
    progress(line.str());
  }
  return summary;
}

}  // namespace gesturecl::data
