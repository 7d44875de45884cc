// Speech features per frame, as paper §3.1 describes them: 26 MFCCs and F0, at 100 fps (10 ms
// hop, 20 ms window) from 16 kHz mono audio (data/audio.hpp).
//
// MFCC (HTK-style, written out here; the FFT is FFTW3's): pre-emphasis y[n] = x[n] - 0.97 x[n-1]
// over the whole signal; frames of `window` samples every `hop`, frame i centred on sample
// i*hop, covering [i*hop - window/2, i*hop + window/2) with zeros outside the signal (so speech
// row i and motion row i describe the same instant, i*hop / sample_rate); a symmetric Hamming window; the power spectrum |X_k|^2 of an
// `fft_size`-point real FFT (zero-padded); `mel_filters` triangular filters equally spaced on
// the HTK mel scale 2595 log10(1 + f/700) between `mel_low` and `mel_high` Hz, evaluated at the
// bins' exact frequencies; log(energy + 1e-6); DCT-II with orthonormal scaling, keeping
// `coefficients` (c0 included); the lifter 1 + (L/2) sin(pi n / L) with L = `lifter`.
//
// F0: aubio's pitch detector (`pitch_method`, default yin, aubio's plain YIN, with threshold
// `pitch_tolerance`) over `pitch_buffer` samples, aligned so that its analysis window is centred
// on each MFCC frame's centre. Frames whose confidence is below `voicing_confidence`, quieter
// than `pitch_silence` dB, or whose pitch is outside [f0_min, f0_max] Hz, are unvoiced and get
// F0 = 0. Then clean_pitch(): voiced runs shorter than `min_voiced_frames` become unvoiced, and
// a frame more than `octave_threshold` octaves from the median of its voiced run (within
// `octave_window` frames each side) is halved or doubled when that brings it closer: YIN's
// octave errors. The defaults are measured against Praat and SPTK's RAPT (docs/data.md, "Pitch").
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "config/features.hpp"
#include "data/audio.hpp"

namespace gesturecl::data {

struct SpeechFeatures {
  int frames = 0;
  int mfcc = 0;               // coefficients per frame
  std::vector<float> values;  // (frames, mfcc + 1): the MFCCs, then F0 in Hz (0: unvoiced)
  float fps = 100.0f;
  float at(int frame, int k) const { return values[size_t(frame) * (mfcc + 1) + k]; }
  float f0(int frame) const { return at(frame, mfcc); }
};

// audio must be mono at config.sample_rate; `source` names it in errors.
SpeechFeatures extract_features(const Audio& audio, const config::FeatureConfig& config,
                                const std::string& source = "audio");

// Frames of a signal of `samples` samples: frame t is centred on sample t * hop (time t * hop /
// sample_rate, where motion frame t is), for every centre inside the signal.
int analysis_frames(long samples, const config::FeatureConfig& config);

// The same features computed as the signal arrives (generate --stream): push() samples (mono,
// at config.sample_rate) in pieces of any size, finish() at the end of the signal, and take()
// hands out the frames that no later sample can change, in order. Every frame has the bits
// extract_features gives for the whole signal (the same pieces over the whole signal): frame t is
// final once the samples up to its centre plus lookahead_samples() have arrived, or at finish().
class FeatureStream {
 public:
  // Throws on invalid settings, naming `source`.
  explicit FeatureStream(const config::FeatureConfig& config, std::string source = "audio");
  ~FeatureStream();
  FeatureStream(const FeatureStream&) = delete;
  FeatureStream& operator=(const FeatureStream&) = delete;
  void push(const float* samples, size_t n);
  void finish();
  // Appends the frames final since the last call ((n, mfcc + 1) rows) to out; returns n.
  int take(std::vector<float>& out);
  long samples() const;  // pushed so far
  bool finished() const;
  // The most samples after a frame's centre that it waits for: the F0 cleaning's
  // max(octave_window, min_voiced_frames - 1) frames plus aubio's 3/4 of its buffer (470 ms
  // with the defaults), or half the MFCC window where that is longer.
  static long lookahead_samples(const config::FeatureConfig& config);

 private:
  struct Impl;
  std::string source_;
  std::unique_ptr<Impl> impl_;
};

// The pieces, for tests. pitch() is the raw detector; clean_pitch() the post-processing above.
std::vector<float> mfcc(const std::vector<float>& samples, const config::FeatureConfig& config, int& frames);
// pitch() runs on up to `threads` threads, ranges of frames side by side (aubio's YIN reads only
// its sliding buffer, so each range warmed up on the buffer's length gives the sequential values).
std::vector<float> pitch(const std::vector<float>& samples, const config::FeatureConfig& config, int frames,
                         int threads = 1);
void clean_pitch(std::vector<float>& f0, const config::FeatureConfig& config);

}  // namespace gesturecl::data
