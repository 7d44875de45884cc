#include "data/audio.hpp"
#include "io/text.hpp"

#include <samplerate.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

namespace gesturecl::data {

namespace {

// Whether libsndfile's log says the header promised more data than the file holds. libsndfile
// then reads what is there and only logs the mismatch.
bool log_says_truncated(SNDFILE* f, const std::string& path) {
  char log[4096] = {0};
  sf_command(f, SFC_GET_LOG_INFO, log, sizeof log);
  std::string s(log);
  // The log may quote the file's name, which may hold any words: search without it.
  for (size_t at; !path.empty() && (at = s.find(path)) != std::string::npos;) s.erase(at, path.size());
  const std::string name = std::filesystem::path(path).filename().string();
  for (size_t at; !name.empty() && (at = s.find(name)) != std::string::npos;) s.erase(at, name.size());
  return s.find("should be") != std::string::npos || s.find("truncated") != std::string::npos ||
         s.find("Length mismatch") != std::string::npos;
}

}  // namespace

Audio read_audio(const std::string& path) {
  if (!std::filesystem::exists(path)) throw DataError(path + ": no such audio file");
  if (!std::filesystem::is_regular_file(path)) throw DataError(path + ": not a regular file");
  SF_INFO info{};
  std::unique_ptr<SNDFILE, int (*)(SNDFILE*)> f(sf_open(path.c_str(), SFM_READ, &info), sf_close);
  if (!f) throw DataError(path + ": cannot read as audio: " + sf_strerror(nullptr));
  if (info.channels <= 0 || info.samplerate <= 0) {
    throw DataError(path + ": invalid header (" + std::to_string(info.channels) + " channels, " +
                    std::to_string(info.samplerate) + " Hz)");
  }
  if (info.frames <= 0) throw DataError(path + ": holds no audio frames");
  // Bounds before anything is allocated: a header's rate of a few Hz would make the resampler
  // ask for gigabytes (and libsamplerate refuses ratios past 256 only after that).
  if (info.samplerate < kMinSampleRate || info.samplerate > kMaxSampleRate) {
    throw DataError(path + ": a sample rate of " + std::to_string(info.samplerate) + " Hz is outside the " +
                    std::to_string(kMinSampleRate) + " to " + std::to_string(kMaxSampleRate) + " Hz of recorded audio");
  }
  if (info.channels > kMaxChannels) {
    throw DataError(path + ": " + std::to_string(info.channels) + " channels (at most " + std::to_string(kMaxChannels) +
                    " are read)");
  }
  if (double(info.frames) / info.samplerate > kMaxSeconds) {
    throw DataError(path + ": " + io::number(double(info.frames) / info.samplerate / 3600) +
                    " hours of audio; a take is at most " + std::to_string(int(kMaxSeconds / 3600)) + " hours (split it)");
  }
  if (log_says_truncated(f.get(), path)) {
    throw DataError(path + ": truncated: the header's data length is larger than the file");
  }
  std::vector<float> interleaved(static_cast<size_t>(info.frames) * info.channels);
  const sf_count_t got = sf_readf_float(f.get(), interleaved.data(), info.frames);
  if (got != info.frames) {
    throw DataError(path + ": truncated: the header promises " + std::to_string(info.frames) +
                    " frames, the file holds " + std::to_string(got));
  }
  Audio a;
  a.sample_rate = info.samplerate;
  a.samples.resize(static_cast<size_t>(info.frames));
  for (sf_count_t i = 0; i < info.frames; ++i) {
    double s = 0;
    for (int c = 0; c < info.channels; ++c) s += interleaved[size_t(i) * info.channels + c];
    a.samples[size_t(i)] = static_cast<float>(s / info.channels);
    if (!std::isfinite(a.samples[size_t(i)])) {
      throw DataError(path + ": sample " + std::to_string(i) + " (at " + std::to_string(double(i) / info.samplerate) +
                      " s) is not finite (nan or inf)");
    }
  }
  return a;
}

Resampler::Resampler(int from, int to) {
  if (from <= 0 || to <= 0) throw DataError("resampling: sample rates must be positive");
  ratio_ = double(to) / from;
  // libsamplerate's own limit, checked before any output is allocated.
  if (ratio_ > 256.0 || ratio_ < 1.0 / 256.0) {
    throw DataError("resampling from " + std::to_string(from) + " to " + std::to_string(to) +
                    " Hz: a ratio past 256 (libsamplerate's limit)");
  }
  block_ = size_t(std::max(1, from / 100));
  int err = 0;
  state_ = src_new(SRC_SINC_BEST_QUALITY, 1, &err);
  if (!state_) throw DataError(std::string("resampling: ") + src_strerror(err));
}

Resampler::~Resampler() { src_delete(static_cast<SRC_STATE*>(state_)); }

void Resampler::process(const float* in, long n, bool last, std::vector<float>& out) {
  float buffer[4096];
  SRC_DATA d{};
  d.data_in = in;
  d.input_frames = n;
  d.src_ratio = ratio_;
  d.end_of_input = last ? 1 : 0;
  // libsamplerate keeps what it cannot use yet; call until it has taken the block (and, at the
  // end, until it gives nothing more).
  for (;;) {
    d.data_out = buffer;
    d.output_frames = long(sizeof buffer / sizeof buffer[0]);
    if (const int err = src_process(static_cast<SRC_STATE*>(state_), &d)) {
      throw DataError(std::string("resampling failed: ") + src_strerror(err));
    }
    out.insert(out.end(), buffer, buffer + d.output_frames_gen);
    d.data_in += d.input_frames_used;
    d.input_frames -= d.input_frames_used;
    if (d.input_frames == 0 && (!last || d.output_frames_gen == 0)) break;
  }
}

void Resampler::push(const float* samples, size_t n, std::vector<float>& out) {
  while (n > 0) {
    const size_t take = std::min(n, block_ - pending_.size());
    pending_.insert(pending_.end(), samples, samples + take);
    samples += take;
    n -= take;
    if (pending_.size() == block_) {
      process(pending_.data(), long(block_), false, out);
      pending_.clear();
    }
  }
}

void Resampler::finish(std::vector<float>& out) {
  process(pending_.data(), long(pending_.size()), true, out);
  pending_.clear();
}

Audio resample(const Audio& audio, int rate) {
  if (audio.sample_rate == rate) return audio;
  Resampler r(audio.sample_rate, rate);
  Audio out;
  out.sample_rate = rate;
  out.samples.reserve(static_cast<size_t>(double(audio.samples.size()) * rate / audio.sample_rate) + 16);
  r.push(audio.samples.data(), audio.samples.size(), out.samples);
  r.finish(out.samples);
  return out;
}

Audio load_speech(const std::string& path, int rate) { return resample(read_audio(path), rate); }

}  // namespace gesturecl::data
