#include "data/features.hpp"

#include <aubio/aubio.h>
#include <fftw3.h>

#include <cmath>
#include <memory>

namespace gesturecl::data {

namespace {

constexpr double kPi = 3.14159265358979323846;

double hz_to_mel(double f) { return 2595.0 * std::log10(1.0 + f / 700.0); }
double mel_to_hz(double m) { return 700.0 * (std::pow(10.0, m / 2595.0) - 1.0); }

// (mel_filters, fft_size / 2 + 1) triangular weights at the bins' frequencies.
std::vector<double> mel_filterbank(const FeatureConfig& c) {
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

void check(const FeatureConfig& c, const std::string& source) {
  if (c.window <= 0 || c.hop <= 0 || c.fft_size < c.window || c.mel_filters <= 0 ||
      c.coefficients <= 0 || c.coefficients > c.mel_filters || !(c.mel_high > c.mel_low) ||
      c.mel_high > c.sample_rate / 2.0f || c.pitch_buffer < c.window) {
    throw DataError(source + ": invalid feature settings (window " + std::to_string(c.window) +
                    ", hop " + std::to_string(c.hop) + ", fft " + std::to_string(c.fft_size) +
                    ", mel filters " + std::to_string(c.mel_filters) + ", coefficients " +
                    std::to_string(c.coefficients) + ", pitch buffer " + std::to_string(c.pitch_buffer) + ")");
  }
}

}  // namespace

std::vector<float> mfcc(const std::vector<float>& samples, const FeatureConfig& c, int& frames) {
  const int N = static_cast<int>(samples.size());
  frames = N >= c.window ? 1 + (N - c.window) / c.hop : 0;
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
    const int start = t * c.hop;
    for (int n = 0; n < c.fft_size; ++n) {
      if (n >= c.window) { in[n] = 0.0f; continue; }
      const int i = start + n;
      const double pre = samples[i] - (i > 0 ? c.preemphasis * samples[i - 1] : 0.0f);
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

std::vector<float> pitch(const std::vector<float>& samples, const FeatureConfig& c, int frames) {
  // aubio's call k sees the last pitch_buffer samples before (k+1)*hop, and YIN's difference
  // function compares the first half of that buffer with its shifts, so its estimate belongs to
  // about the buffer's first half: centre (k+1)*hop - 3*buffer/4 (measured: with buffer/2 as
  // the centre, a frequency step showed 1.5 frames early against RAPT). Prepending P zeros and
  // dropping the first m results centres call m + i on frame i's centre i*hop + window/2:
  // P = (m+1)*hop - 3*buffer/4 - window/2 >= 0.
  int m = 0;
  while ((m + 1) * c.hop - 3 * c.pitch_buffer / 4 - c.window / 2 < 0) ++m;
  const int P = (m + 1) * c.hop - 3 * c.pitch_buffer / 4 - c.window / 2;
  std::unique_ptr<aubio_pitch_t, void (*)(aubio_pitch_t*)> det(
      new_aubio_pitch(c.pitch_method.c_str(), uint_t(c.pitch_buffer), uint_t(c.hop), uint_t(c.sample_rate)),
      del_aubio_pitch);
  if (!det) throw DataError("aubio: cannot create the pitch detector '" + c.pitch_method + "'");
  aubio_pitch_set_unit(det.get(), "Hz");
  aubio_pitch_set_silence(det.get(), -60.0f);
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

SpeechFeatures extract_features(const Audio& audio, const FeatureConfig& c, const std::string& source) {
  check(c, source);
  if (audio.sample_rate != c.sample_rate) {
    throw DataError(source + ": audio at " + std::to_string(audio.sample_rate) + " Hz, features need " +
                    std::to_string(c.sample_rate) + " (resample first)");
  }
  SpeechFeatures f;
  f.mfcc = c.coefficients;
  f.fps = float(c.sample_rate) / c.hop;
  const std::vector<float> cep = mfcc(audio.samples, c, f.frames);
  if (f.frames == 0) {
    throw DataError(source + ": " + std::to_string(audio.samples.size()) +
                    " samples, shorter than one analysis window (" + std::to_string(c.window) + ")");
  }
  const std::vector<float> f0 = pitch(audio.samples, c, f.frames);
  f.values.resize(size_t(f.frames) * (f.mfcc + 1));
  for (int t = 0; t < f.frames; ++t) {
    for (int k = 0; k < f.mfcc; ++k) f.values[size_t(t) * (f.mfcc + 1) + k] = cep[size_t(t) * f.mfcc + k];
    f.values[size_t(t) * (f.mfcc + 1) + f.mfcc] = f0[size_t(t)];
  }
  return f;
}

}  // namespace gesturecl::data
