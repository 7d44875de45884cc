#include "data/features.hpp"

#include <aubio/aubio.h>
#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace gesturecl::data {

namespace {

constexpr double kPi = 3.14159265358979323846;

double hz_to_mel(double f) { return 2595.0 * std::log10(1.0 + f / 700.0); }
double mel_to_hz(double m) { return 700.0 * (std::pow(10.0, m / 2595.0) - 1.0); }

// (mel_filters, fft_size / 2 + 1) triangular weights at the bins' frequencies.
std::vector<double> mel_filterbank(const config::FeatureConfig& c) {
  const int bins = c.fft_size / 2 + 1;
  std::vector<double> edges(size_t(c.mel_filters) + 2);
  const double lo = hz_to_mel(c.mel_low), hi = hz_to_mel(c.mel_high);
  for (size_t i = 0; i < edges.size(); ++i) edges[i] = mel_to_hz(lo + (hi - lo) * double(i) / (edges.size() - 1));
  std::vector<double> w(size_t(c.mel_filters) * bins, 0.0);
  for (int m = 0; m < c.mel_filters; ++m) {
    for (int k = 0; k < bins; ++k) {
      const double f = double(k) * c.sample_rate / c.fft_size;
      const double down = (f - edges[m]) / (edges[m + 1] - edges[m]);
      const double up = (edges[m + 2] - f) / (edges[m + 2] - edges[m + 1]);
      w[size_t(m) * bins + k] = std::max(0.0, std::min(down, up));
    }
  }
  return w;
}

void check(const config::FeatureConfig& c, const std::string& source) {
  if (c.window < 16 || c.hop <= 0 || c.fft_size < c.window || c.mel_filters <= 0 ||
      c.coefficients <= 0 || c.coefficients > c.mel_filters || !(c.mel_high > c.mel_low) ||
      c.mel_high > c.sample_rate / 2.0f || c.pitch_buffer < c.window) {
    throw DataError(source + ": invalid feature settings (window " + std::to_string(c.window) +
                    ", hop " + std::to_string(c.hop) + ", fft " + std::to_string(c.fft_size) +
                    ", mel filters " + std::to_string(c.mel_filters) + ", coefficients " +
                    std::to_string(c.coefficients) + ", pitch buffer " + std::to_string(c.pitch_buffer) +
                    "; the window needs at least 16 samples, the FFT and the pitch buffer at least the window)");
  }
}

}  // namespace

int analysis_frames(long samples, const config::FeatureConfig& c) { return samples > 0 ? int(1 + (samples - 1) / c.hop) : 0; }

std::vector<float> mfcc(const std::vector<float>& samples, const config::FeatureConfig& c, int& frames) {
  const int N = static_cast<int>(samples.size());
  frames = analysis_frames(N, c);
  const int bins = c.fft_size / 2 + 1, M = c.mel_filters, K = c.coefficients;
  const std::vector<double> fbank = mel_filterbank(c);
  std::vector<double> window(size_t(c.window));
  for (int n = 0; n < c.window; ++n) window[n] = 0.54 - 0.46 * std::cos(2 * kPi * n / (c.window - 1));
  std::vector<double> dct(static_cast<size_t>(K) * M), lift(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) {
    const double scale = std::sqrt((k == 0 ? 1.0 : 2.0) / M);
    for (int m = 0; m < M; ++m) dct[size_t(k) * M + m] = scale * std::cos(kPi * k * (m + 0.5) / M);
    lift[k] = c.lifter > 0 ? 1.0 + 0.5 * c.lifter * std::sin(kPi * k / c.lifter) : 1.0;
  }

  float* in = fftwf_alloc_real(size_t(c.fft_size));
  fftwf_complex* spec = fftwf_alloc_complex(size_t(bins));
  fftwf_plan plan = fftwf_plan_dft_r2c_1d(c.fft_size, in, spec, FFTW_ESTIMATE);
  std::vector<float> out(size_t(frames) * K);
  std::vector<double> mel(static_cast<size_t>(M));
  for (int t = 0; t < frames; ++t) {
    const int start = t * c.hop - c.window / 2;  // centred on t * hop; zeros outside the signal
    for (int n = 0; n < c.fft_size; ++n) {
      if (n >= c.window) { in[n] = 0.0f; continue; }
      const int i = start + n;
      // Pre-emphasis over the signal (y[0] = x[0]); zeros outside it.
      const double pre = (i < 0 || i >= N) ? 0.0 : samples[size_t(i)] - (i > 0 ? c.preemphasis * samples[size_t(i) - 1] : 0.0f);
      in[n] = static_cast<float>(pre * window[n]);
    }
    fftwf_execute(plan);
    for (int m = 0; m < M; ++m) {
      double e = 0;
      for (int k = 0; k < bins; ++k) {
        const double w = fbank[size_t(m) * bins + k];
        if (w != 0.0) e += w * (double(spec[k][0]) * spec[k][0] + double(spec[k][1]) * spec[k][1]);
      }
      mel[m] = std::log(e + 1e-6);
    }
    for (int k = 0; k < K; ++k) {
      double s = 0;
      for (int m = 0; m < M; ++m) s += dct[size_t(k) * M + m] * mel[m];
      out[size_t(t) * K + k] = static_cast<float>(s * lift[k]);
    }
  }
  fftwf_destroy_plan(plan);
  fftwf_free(spec);
  fftwf_free(in);
  return out;
}

std::vector<float> pitch(const std::vector<float>& samples, const config::FeatureConfig& c, int frames) {
  // aubio's call k sees the last pitch_buffer samples before (k+1)*hop, and YIN's difference
  // function compares the first half of that buffer with its shifts, so its estimate belongs to
  // about the buffer's first half: centre (k+1)*hop - 3*buffer/4 (measured: with buffer/2 as
  // the centre, a frequency step showed 1.5 frames early against RAPT). Prepending P zeros and
  // dropping the first m results centres call m + i on frame i's centre i*hop:
  // P = (m+1)*hop - 3*buffer/4 >= 0.
  int m = 0;
  while ((m + 1) * c.hop - 3 * c.pitch_buffer / 4 < 0) ++m;
  const int P = (m + 1) * c.hop - 3 * c.pitch_buffer / 4;
  std::unique_ptr<aubio_pitch_t, void (*)(aubio_pitch_t*)> det(
      new_aubio_pitch(c.pitch_method.c_str(), uint_t(c.pitch_buffer), uint_t(c.hop), uint_t(c.sample_rate)),
      del_aubio_pitch);
  if (!det) throw DataError("aubio: cannot create the pitch detector '" + c.pitch_method + "'");
  aubio_pitch_set_unit(det.get(), "Hz");
  aubio_pitch_set_silence(det.get(), c.pitch_silence);
  if (c.pitch_tolerance > 0) aubio_pitch_set_tolerance(det.get(), c.pitch_tolerance);
  std::unique_ptr<fvec_t, void (*)(fvec_t*)> in(new_fvec(uint_t(c.hop)), del_fvec), out(new_fvec(1), del_fvec);
  std::vector<float> f0(size_t(frames), 0.0f);
  const long total = long(frames + m) * c.hop;
  for (long k = 0; (k + 1) * c.hop <= total; ++k) {
    for (int n = 0; n < c.hop; ++n) {
      const long i = k * c.hop + n - P;
      in->data[n] = (i >= 0 && i < long(samples.size())) ? samples[size_t(i)] : 0.0f;
    }
    aubio_pitch_do(det.get(), in.get(), out.get());
    const long frame = k - m;
    if (frame < 0 || frame >= frames) continue;
    const float hz = out->data[0], confidence = aubio_pitch_get_confidence(det.get());
    if (confidence >= c.voicing_confidence && hz >= c.f0_min && hz <= c.f0_max) f0[size_t(frame)] = hz;
  }
  return f0;
}

void clean_pitch(std::vector<float>& f0, const config::FeatureConfig& c) {
  const size_t T = f0.size();
  // Voiced runs [begin, end).
  std::vector<std::pair<size_t, size_t>> runs;
  for (size_t t = 0; t < T;) {
    if (f0[t] <= 0) { ++t; continue; }
    size_t e = t;
    while (e < T && f0[e] > 0) ++e;
    runs.emplace_back(t, e);
    t = e;
  }
  std::vector<float> window;
  for (const auto& [b, e] : runs) {
    if (e - b < size_t(std::max(1, c.min_voiced_frames))) {
      std::fill(f0.begin() + long(b), f0.begin() + long(e), 0.0f);
      continue;
    }
    if (c.octave_window <= 0) continue;
    const std::vector<float> raw(f0.begin() + long(b), f0.begin() + long(e));  // medians of the uncorrected run
    for (size_t t = b; t < e; ++t) {
      const size_t lo = t >= b + size_t(c.octave_window) ? t - size_t(c.octave_window) : b;
      const size_t hi = std::min(e, t + size_t(c.octave_window) + 1);
      window.assign(raw.begin() + long(lo - b), raw.begin() + long(hi - b));
      std::nth_element(window.begin(), window.begin() + long(window.size() / 2), window.end());
      const double median = window[window.size() / 2];
      const double off = std::log2(raw[t - b] / median);
      if (std::abs(off) <= c.octave_threshold) continue;
      const double moved = off > 0 ? raw[t - b] / 2.0 : raw[t - b] * 2.0;
      if (std::abs(std::log2(moved / median)) < std::abs(off) && moved >= c.f0_min && moved <= c.f0_max)
        f0[t] = static_cast<float>(moved);
    }
  }
}

SpeechFeatures extract_features(const Audio& audio, const config::FeatureConfig& c, const std::string& source) {
  check(c, source);
  if (audio.sample_rate != c.sample_rate) {
    throw DataError(source + ": audio at " + std::to_string(audio.sample_rate) + " Hz, features need " +
                    std::to_string(c.sample_rate) + " (resample first)");
  }
  SpeechFeatures f;
  f.mfcc = c.coefficients;
  f.fps = float(c.sample_rate) / c.hop;
  if (audio.samples.size() < size_t(c.window)) {
    throw DataError(source + ": " + std::to_string(audio.samples.size()) +
                    " samples, shorter than one analysis window (" + std::to_string(c.window) + ")");
  }
  const std::vector<float> cep = mfcc(audio.samples, c, f.frames);
  std::vector<float> f0 = pitch(audio.samples, c, f.frames);
  clean_pitch(f0, c);
  for (size_t i = 0; i < cep.size(); ++i)
    if (!std::isfinite(cep[i])) {
      throw DataError(source + ": the MFCCs of frame " + std::to_string(i / size_t(f.mfcc)) + " are not finite");
    }
  f.values.resize(size_t(f.frames) * (f.mfcc + 1));
  for (int t = 0; t < f.frames; ++t) {
    for (int k = 0; k < f.mfcc; ++k) f.values[size_t(t) * (f.mfcc + 1) + k] = cep[size_t(t) * f.mfcc + k];
    f.values[size_t(t) * (f.mfcc + 1) + f.mfcc] = f0[size_t(t)];
  }
  return f;
}

}  // namespace gesturecl::data
