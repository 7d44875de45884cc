#include "data/synth/synth_corpus.hpp"

#include "io/atomic_file.hpp"

#include <sndfile.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "data/synth/synth_motion.hpp"
#include "data/synth/synth_speech.hpp"

namespace gesturecl::data {

namespace fs = std::filesystem;

namespace {

void write_wav(const std::string& path, const Audio& a) {
  io::TempFile tmp(path + ".tmp");
  SF_INFO info{};
  info.channels = 1;
  info.samplerate = a.sample_rate;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(tmp.path().c_str(), SFM_WRITE, &info);
  if (f == nullptr) throw DataError(tmp.path() + ": cannot write: " + sf_strerror(nullptr));
  const sf_count_t n = sf_writef_float(f, a.samples.data(), sf_count_t(a.samples.size()));
  sf_close(f);
  if (n != sf_count_t(a.samples.size())) throw DataError(path + ": write failed (a full disk?)");
  tmp.commit(path);
}

void write_tsv(const std::string& path, const std::vector<PhaseSegment>& phases) {
  std::ostringstream o;
  o << "start\tend\tlabel\n" << std::fixed << std::setprecision(3);
  for (const PhaseSegment& p : phases) o << p.start << "\t" << p.end << "\t" << phase_name(p.phase) << "\n";
  io::write_file_atomic(path, o.str());
}

// A folder synth may replace: only synth_NNN.{wav,bvh,tsv} in it.
bool is_synthetic_corpus(const std::string& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() < 13 || n.compare(0, 6, "synth_") != 0) return false;
    const std::string ext = e.path().extension().string();
    if (ext != ".wav" && ext != ".bvh" && ext != ".tsv") return false;
  }
  return !ec;
}

}  // namespace

SynthSummary synthesize_corpus(const std::string& dir, const SynthOptions& o,
                               const std::function<void(const std::string&)>& progress) {
  if (!(o.minutes > 0) || !(o.take_seconds >= 5)) throw DataError("synth: need minutes > 0 and takes of at least 5 s");
  // Written as a unit: into a staging folder, renamed to dir at the end (io/atomic_file.hpp).
  io::StagingDir staging(dir, is_synthetic_corpus, "synthetic corpus (synth_NNN.wav/.bvh/.tsv only)");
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
    const std::string stem = (fs::path(staging.path()) / name).string();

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
  staging.commit();
  return summary;
}

}  // namespace gesturecl::data
