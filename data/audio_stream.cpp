#include "data/audio_stream.hpp"

#include <sndfile.h>
#include <unistd.h>

#include <cmath>

namespace gesturecl::data {

RawPcm::Encoding raw_encoding(const std::string& name) {
  if (name == "s16le") return RawPcm::S16;
  if (name == "s32le") return RawPcm::S32;
  if (name == "f32le") return RawPcm::F32;
  throw DataError("raw PCM encoding '" + name + "': use s16le, s32le or f32le");
}

struct AudioStream::Handles {
  SNDFILE* file = nullptr;
  ~Handles() {
    if (file) sf_close(file);
  }
};

AudioStream::AudioStream(const std::string& path, const std::optional<RawPcm>& raw, int rate)
    : name_(path == "-" ? std::string("standard input") : path), rate_(rate), h_(std::make_unique<Handles>()) {
  SF_INFO info{};
  if (raw) {
    info.samplerate = raw->rate;
    info.channels = raw->channels;
    info.format = SF_FORMAT_RAW | SF_ENDIAN_LITTLE |
                  (raw->encoding == RawPcm::S16 ? SF_FORMAT_PCM_16 : raw->encoding == RawPcm::S32 ? SF_FORMAT_PCM_32 : SF_FORMAT_FLOAT);
    if (raw->rate < kMinSampleRate || raw->rate > kMaxSampleRate) {
      throw DataError(name_ + ": raw PCM at " + std::to_string(raw->rate) + " Hz is outside the " +
                      std::to_string(kMinSampleRate) + " to " + std::to_string(kMaxSampleRate) + " Hz of recorded audio");
    }
    if (raw->channels < 1 || raw->channels > kMaxChannels) {
      throw DataError(name_ + ": raw PCM with " + std::to_string(raw->channels) + " channels (1 to " +
                      std::to_string(kMaxChannels) + ")");
    }
  }
  // libsndfile reads a header from a pipe without seeking (WAV, AU, ...); standard input stays
  // open after the stream (close_desc false).
  h_->file = path == "-" ? sf_open_fd(STDIN_FILENO, SFM_READ, &info, SF_FALSE) : sf_open(path.c_str(), SFM_READ, &info);
  if (!h_->file) {
    throw DataError(name_ + ": cannot read as an audio stream: " + sf_strerror(nullptr) +
                    (raw ? "" : " (raw PCM needs --raw ENCODING with --rate and --channels)"));
  }
  if (info.samplerate < kMinSampleRate || info.samplerate > kMaxSampleRate) {
    throw DataError(name_ + ": a sample rate of " + std::to_string(info.samplerate) + " Hz is outside the " +
                    std::to_string(kMinSampleRate) + " to " + std::to_string(kMaxSampleRate) + " Hz of recorded audio");
  }
  if (info.channels < 1 || info.channels > kMaxChannels) {
    throw DataError(name_ + ": " + std::to_string(info.channels) + " channels (1 to " + std::to_string(kMaxChannels) + ")");
  }
  source_rate_ = info.samplerate;
  channels_ = info.channels;
  if (source_rate_ != rate_) {
    try {
      resampler_ = std::make_unique<Resampler>(source_rate_, rate_);
    } catch (const DataError& e) {
      throw DataError(name_ + ": " + e.what());
    }
  }
}

AudioStream::~AudioStream() = default;

bool AudioStream::read(size_t frames, std::vector<float>& out) {
  if (ended_) return false;
  interleaved_.resize(frames * size_t(channels_));
  const sf_count_t got = sf_readf_float(h_->file, interleaved_.data(), sf_count_t(frames));
  if (got < 0) throw DataError(name_ + ": read error: " + sf_strerror(h_->file));
  mono_.resize(size_t(got));
  for (sf_count_t i = 0; i < got; ++i) {
    double s = 0;
    for (int c = 0; c < channels_; ++c) s += interleaved_[size_t(i) * channels_ + c];
    mono_[size_t(i)] = static_cast<float>(s / channels_);
    if (!std::isfinite(mono_[size_t(i)])) {
      const long at = source_frames_ + long(i);
      throw DataError(name_ + ": sample " + std::to_string(at) + " (at " + std::to_string(double(at) / source_rate_) +
                      " s) is not finite (nan or inf)");
    }
  }
  source_frames_ += long(got);
  // Fewer frames than asked for: the end of the stream (libsndfile reads until it has them).
  ended_ = size_t(got) < frames;
  if (!resampler_) {
    out.insert(out.end(), mono_.begin(), mono_.end());
  } else {
    resampler_->push(mono_.data(), mono_.size(), out);
    if (ended_) resampler_->finish(out);
  }
  return !ended_ || got > 0;
}

}  // namespace gesturecl::data
