// The speech features' settings ([features], data/features.hpp computes them) and how a 20 fps
// speech frame comes from them ([model] speech_frames and speech_window, data/windows.hpp).
#pragma once

#include <string>

namespace gesturecl::config {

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
  float pitch_tolerance = 0.15f;  // aubio's yin/yinfast/yinfft threshold; 0: aubio's default
  float pitch_silence = -60.0f;   // dB: quieter buffers are unvoiced
  float voicing_confidence = 0.5f;
  float f0_min = 60.0f;
  float f0_max = 500.0f;
  int min_voiced_frames = 3;        // shorter voiced runs become unvoiced (1: keep all)
  int octave_window = 25;           // frames each side for the octave check (0: off)
  float octave_threshold = 0.7f;    // octaves from the run's median beyond which F0 is halved/doubled
};

// How a 20 fps speech frame comes from the 100 fps features ([model] speech_frames and
// speech_window): Pick takes 100 fps frame 5t + o (our reading of §3.1), Mean the mean of the
// `window` frames centred on it (a low-pass before the decimation, as Kucherenko et al.'s 20 fps
// features are averaged; the ends repeat the edge frame).
struct SpeechFrames {
  enum Mode { Pick, Mean };
  Mode mode = Pick;
  int window = 5;  // Mean: odd, 100 fps frames
};

}  // namespace gesturecl::config
