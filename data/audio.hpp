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
// Resampled to `rate` (unchanged when it already has that rate).
Audio resample(const Audio& audio, int rate);
// read_audio + resample: what the feature extraction reads.
Audio load_speech(const std::string& path, int rate = 16000);

}  // namespace gesturecl::data
