// Audio input for the speech features: any file libsndfile reads (WAV, FLAC, ...), mixed to mono
// and resampled with libsamplerate (SRC_SINC_BEST_QUALITY) to the feature rate (16 kHz). Errors
// (a missing or unreadable file, an unsupported sample format, a truncated data chunk) throw
// DataError naming the file and the problem.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "io/error.hpp"

namespace gesturecl::data {

// An input error of the data pipeline: io's, so that one catch covers both rooms.
using DataError = io::InputError;

struct Audio {
  std::vector<float> samples;  // mono, in [-1, 1]
  int sample_rate = 0;
  double seconds() const { return sample_rate ? double(samples.size()) / sample_rate : 0.0; }
};

// What read_audio accepts before it allocates anything: a rate of recorded audio, a sane channel
// count and at most 4 hours (a take; longer recordings are split).
constexpr int kMinSampleRate = 1000, kMaxSampleRate = 768000, kMaxChannels = 64;
constexpr double kMaxSeconds = 4 * 3600.0;

// The file's samples mixed to mono (the mean of the channels), at the file's rate.
Audio read_audio(const std::string& path);
// Resampled to `rate` (unchanged when it already has that rate): a Resampler fed all of it.
Audio resample(const Audio& audio, int rate);

// libsamplerate's SRC_SINC_BEST_QUALITY through its streaming interface, fed in blocks of 10 ms
// of the source from its start (the last block shorter, with end_of_input), whatever the pieces
// push() gets: so a signal resampled as it arrives (generate --stream) and resampled whole
// (resample()) are the same samples, bit for bit. Throws DataError on a ratio past 256.
class Resampler {
 public:
  Resampler(int from, int to);
  ~Resampler();
  Resampler(const Resampler&) = delete;
  Resampler& operator=(const Resampler&) = delete;
  // Appends to out what the blocks complete so far give.
  void push(const float* samples, size_t n, std::vector<float>& out);
  // The end of the signal: the last block and what the filter still holds.
  void finish(std::vector<float>& out);

 private:
  void process(const float* in, long n, bool last, std::vector<float>& out);
  double ratio_;
  size_t block_;
  std::vector<float> pending_;  // source samples of the block not yet full
  void* state_ = nullptr;       // SRC_STATE
};
// read_audio + resample: what the feature extraction reads.
Audio load_speech(const std::string& path, int rate = 16000);

}  // namespace gesturecl::data
