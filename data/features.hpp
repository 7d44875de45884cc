// Speech features per frame, as paper §3.1 describes them: 26 MFCCs and F0, at 100 fps (10 ms
// hop, 20 ms window) from 16 kHz mono audio (data/audio.hpp).
//
// MFCC (HTK-style, written out here; the FFT is FFTW3's): pre-emphasis y[n] = x[n] - 0.97 x[n-1]
// over the whole signal; frames of `window` samples every `hop`, frame i covering
// [i*hop, i*hop + window); a symmetric Hamming window; the power spectrum |X_k|^2 of an
// `fft_size`-point real FFT (zero-padded); `mel_filters` triangular filters equally spaced on
// the HTK mel scale 2595 log10(1 + f/700) between `mel_low` and `mel_high` Hz, evaluated at the
// bins' exact frequencies; log(energy + 1e-6); DCT-II with orthonormal scaling, keeping
// `coefficients` (c0 included); the lifter 1 + (L/2) sin(pi n / L) with L = `lifter`.
//
// F0: aubio's pitch detector (`pitch_method`, default yin, aubio's plain YIN) over `pitch_buffer` samples,
// aligned so that its analysis window is centred on each MFCC frame's centre. Frames whose
// confidence is below `voicing_confidence`, or whose pitch is outside [f0_min, f0_max] Hz, are
// unvoiced and get F0 = 0.
#pragma once

#include <string>
#include <vector>

#include "data/audio.hpp"

namespace gesturecl::data {

struct FeatureConfig {
  int sample_rate = 16000;
  int window = 320;  // samples: 20 ms (§3.1)
  int hop = 160;     // samples: 10 ms, 100 fps
  float preemphasis = 0.97f;
  int fft_size = 512;
  int mel_filters = 26;
  int coefficients = 26;
  int lifter = 22;
  float mel_low = 0.0f;
  float mel_high = 8000.0f;
  std::string pitch_method = "yin";
  int pitch_buffer = 1024;  // samples: 64 ms, two periods of 31 Hz
  float voicing_confidence = 0.7f;
  float f0_min = 60.0f;
  float f0_max = 500.0f;
};

struct SpeechFeatures {
  int frames = 0;
  int mfcc = 0;               // coefficients per frame
  std::vector<float> values;  // (frames, mfcc + 1): the MFCCs, then F0 in Hz (0: unvoiced)
  float fps = 100.0f;
  float at(int frame, int k) const { return values[size_t(frame) * (mfcc + 1) + k]; }
  float f0(int frame) const { return at(frame, mfcc); }
};

// audio must be mono at config.sample_rate; `source` names it in errors.
SpeechFeatures extract_features(const Audio& audio, const FeatureConfig& config,
                                const std::string& source = "audio");

// The pieces, for tests.
std::vector<float> mfcc(const std::vector<float>& samples, const FeatureConfig& config, int& frames);
std::vector<float> pitch(const std::vector<float>& samples, const FeatureConfig& config, int frames);

}  // namespace gesturecl::data
