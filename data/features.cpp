#include "data/features.hpp"

#include <aubio/aubio.h>
#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <thread>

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

// One MFCC frame at a time (what mfcc() and FeatureStream share, so that both give the same
// bits): the filterbank, window, DCT and lifter, and FFTW's plan and buffers.
class MfccAnalysis {
 public:
  explicit MfccAnalysis(const config::FeatureConfig& c)
      : c_(c), bins_(c.fft_size / 2 + 1), fbank_(mel_filterbank(c)), window_(size_t(c.window)),
        dct_(size_t(c.coefficients) * c.mel_filters), lift_(size_t(c.coefficients)), mel_(size_t(c.mel_filters)) {
    const int M = c.mel_filters, K = c.coefficients;
    for (int n = 0; n < c.window; ++n) window_[n] = 0.54 - 0.46 * std::cos(2 * kPi * n / (c.window - 1));
    for (int k = 0; k < K; ++k) {
      const double scale = std::sqrt((k == 0 ? 1.0 : 2.0) / M);
      for (int m = 0; m < M; ++m) dct_[size_t(k) * M + m] = scale * std::cos(kPi * k * (m + 0.5) / M);
      lift_[k] = c.lifter > 0 ? 1.0 + 0.5 * c.lifter * std::sin(kPi * k / c.lifter) : 1.0;
    }
    in_ = fftwf_alloc_real(size_t(c.fft_size));
    spec_ = fftwf_alloc_complex(size_t(bins_));
    plan_ = fftwf_plan_dft_r2c_1d(c.fft_size, in_, spec_, FFTW_ESTIMATE);
  }
  ~MfccAnalysis() {
    fftwf_destroy_plan(plan_);
    fftwf_free(spec_);
    fftwf_free(in_);
  }
  MfccAnalysis(const MfccAnalysis&) = delete;
  MfccAnalysis& operator=(const MfccAnalysis&) = delete;

  // Frame t's `coefficients` values into out. sample(i) is signal sample i, for i in
  // [t * hop - window / 2 - 1, t * hop - window / 2 + window) inside [0, N); N: the samples known.
  template <class Sample>
  void frame(int t, long N, const Sample& sample, float* out) {
    const config::FeatureConfig& c = c_;
    const int M = c.mel_filters, K = c.coefficients;
    const long start = long(t) * c.hop - c.window / 2;  // centred on t * hop; zeros outside the signal
    for (int n = 0; n < c.fft_size; ++n) {
      if (n >= c.window) { in_[n] = 0.0f; continue; }
      const long i = start + n;
      // Pre-emphasis over the signal (y[0] = x[0]); zeros outside it.
      const double pre = (i < 0 || i >= N) ? 0.0 : sample(i) - (i > 0 ? c.preemphasis * sample(i - 1) : 0.0f);
      in_[n] = static_cast<float>(pre * window_[n]);
    }
    fftwf_execute(plan_);
    for (int m = 0; m < M; ++m) {
      double e = 0;
      for (int k = 0; k < bins_; ++k) {
        const double w = fbank_[size_t(m) * bins_ + k];
        if (w != 0.0) e += w * (double(spec_[k][0]) * spec_[k][0] + double(spec_[k][1]) * spec_[k][1]);
      }
      mel_[m] = std::log(e + 1e-6);
    }
    for (int k = 0; k < K; ++k) {
      double s = 0;
      for (int m = 0; m < M; ++m) s += dct_[size_t(k) * M + m] * mel_[m];
      out[k] = static_cast<float>(s * lift_[k]);
    }
  }

 private:
  const config::FeatureConfig c_;
  const int bins_;
  const std::vector<double> fbank_;
  std::vector<double> window_, dct_, lift_, mel_;
  float* in_ = nullptr;
  fftwf_complex* spec_ = nullptr;
  fftwf_plan plan_ = nullptr;
};

// aubio's pitch detector fed one hop of samples a call. Call k sees the last pitch_buffer
// samples before (k+1)*hop, and YIN's difference function compares the first half of that
// buffer with its shifts, so its estimate belongs to about the buffer's first half: centre
// (k+1)*hop - 3*buffer/4 (measured: with buffer/2 as the centre, a frequency step showed 1.5
// frames early against RAPT). Prepending P zeros and dropping the first m results centres call
// m + i on frame i's centre i*hop: P = (m+1)*hop - 3*buffer/4 >= 0. So call k reads signal
// samples [k*hop - P, (k+1)*hop - P) and gives frame k - m.
class PitchTracker {
 public:
  explicit PitchTracker(const config::FeatureConfig& c)
      : c_(c),
        det_(new_aubio_pitch(c.pitch_method.c_str(), uint_t(c.pitch_buffer), uint_t(c.hop), uint_t(c.sample_rate)),
             del_aubio_pitch),
        in_(new_fvec(uint_t(c.hop)), del_fvec),
        out_(new_fvec(1), del_fvec) {
    while ((m_ + 1) * c.hop - 3 * c.pitch_buffer / 4 < 0) ++m_;
    P_ = (m_ + 1) * c.hop - 3 * c.pitch_buffer / 4;
    if (!det_) throw DataError("aubio: cannot create the pitch detector '" + c.pitch_method + "'");
    aubio_pitch_set_unit(det_.get(), "Hz");
    aubio_pitch_set_silence(det_.get(), c.pitch_silence);
    if (c.pitch_tolerance > 0) aubio_pitch_set_tolerance(det_.get(), c.pitch_tolerance);
  }
  int delay_calls() const { return m_; }
  long first_sample(long k) const { return k * c_.hop - P_; }
  // Call k (k = 0, 1, ... in order) on signal samples [first_sample(k), first_sample(k) + hop),
  // zeros outside [0, N); returns frame k - m's F0 (0: unvoiced; before the voicing decision
  // frames below 0 are dropped by the caller).
  template <class Sample>
  float call(long k, long N, const Sample& sample) {
    for (int n = 0; n < c_.hop; ++n) {
      const long i = first_sample(k) + n;
      in_->data[n] = (i >= 0 && i < N) ? sample(i) : 0.0f;
    }
    aubio_pitch_do(det_.get(), in_.get(), out_.get());
    const float hz = out_->data[0], confidence = aubio_pitch_get_confidence(det_.get());
    return confidence >= c_.voicing_confidence && hz >= c_.f0_min && hz <= c_.f0_max ? hz : 0.0f;
  }

 private:
  const config::FeatureConfig c_;
  int m_ = 0, P_ = 0;
  std::unique_ptr<aubio_pitch_t, void (*)(aubio_pitch_t*)> det_;
  std::unique_ptr<fvec_t, void (*)(fvec_t*)> in_, out_;
};

// clean_pitch() one frame at a time: voiced runs shorter than min_voiced_frames become
// unvoiced, and a frame more than octave_threshold octaves from the median of its run's raw
// values within octave_window frames each side is halved or doubled when that brings it closer.
// A frame is final once its run has reached min_voiced_frames and octave_window frames after it
// are known (or the run has ended), so it needs at most max(octave_window, min_voiced_frames - 1)
// frames of lookahead.
class PitchCleaner {
 public:
  explicit PitchCleaner(const config::FeatureConfig& c)
      : c_(c), min_run_(size_t(std::max(1, c.min_voiced_frames))), w_(size_t(std::max(0, c.octave_window))) {}
  void push(float raw) {
    if (raw > 0) {
      run_.push_back(raw);
      emit(false);
      return;
    }
    end_run();
    out_.push_back(raw);
  }
  void end_run() {
    emit(true);
    run_.clear();
    done_ = 0;
  }
  std::vector<float>& out() { return out_; }

 private:
  void emit(bool ended) {
    const size_t n = run_.size();
    if (n < min_run_) {
      if (ended) out_.insert(out_.end(), n, 0.0f);
      return;
    }
    for (; done_ < n; ++done_) {
      const size_t t = done_;
      if (!ended && t + w_ + 1 > n) return;  // its window reaches past what is known
      out_.push_back(corrected(t, n));
    }
  }
  // The run's frame t, of the n known (all n when the run has ended, else at least t + w + 1).
  float corrected(size_t t, size_t n) {
    const float raw = run_[t];
    if (c_.octave_window <= 0) return raw;
    const size_t lo = t >= w_ ? t - w_ : 0, hi = std::min(n, t + w_ + 1);
    window_.assign(run_.begin() + long(lo), run_.begin() + long(hi));
    std::nth_element(window_.begin(), window_.begin() + long(window_.size() / 2), window_.end());
    const double median = window_[window_.size() / 2];
    const double off = std::log2(raw / median);
    if (std::abs(off) <= c_.octave_threshold) return raw;
    const double moved = off > 0 ? raw / 2.0 : raw * 2.0;
    if (std::abs(std::log2(moved / median)) < std::abs(off) && moved >= c_.f0_min && moved <= c_.f0_max)
      return static_cast<float>(moved);
    return raw;
  }
  const config::FeatureConfig c_;
  const size_t min_run_, w_;
  std::vector<float> run_;  // the raw values of the voiced run going on
  size_t done_ = 0;         // its frames already final
  std::vector<float> out_, window_;
};

std::vector<float> mfcc(const std::vector<float>& samples, const config::FeatureConfig& c, int& frames) {
  const long N = long(samples.size());
  frames = analysis_frames(N, c);
  MfccAnalysis analysis(c);
  std::vector<float> out(size_t(frames) * c.coefficients);
  const auto sample = [&](long i) { return samples[size_t(i)]; };
  for (int t = 0; t < frames; ++t) analysis.frame(t, N, sample, &out[size_t(t) * c.coefficients]);
  return out;
}

std::vector<float> pitch(const std::vector<float>& samples, const config::FeatureConfig& c, int frames, int threads) {
  const long N = long(samples.size());
  const auto sample = [&](long i) { return samples[size_t(i)]; };
  std::vector<float> f0(size_t(frames), 0.0f);
  const int m = PitchTracker(c).delay_calls();
  const long calls = long(frames) + m;
  // aubio's YIN reads only the last pitch_buffer samples of each call (its sliding buffer), so
  // a detector that starts `warm` calls before its range holds the same buffer at the range's
  // first call as one that ran from the start: ranges run side by side give the same values.
  const long warm = (c.pitch_buffer + c.hop - 1) / c.hop;
  const long parts = std::max(1L, std::min<long>(threads, calls / 1000));
  std::vector<std::unique_ptr<PitchTracker>> trackers;  // made here: aubio's set-up is not thread-safe
  for (long p = 0; p < parts; ++p) trackers.push_back(std::make_unique<PitchTracker>(c));
  const auto run = [&](long p) {
    const long begin = calls * p / parts, end = calls * (p + 1) / parts;
    PitchTracker& tracker = *trackers[size_t(p)];
    for (long k = std::max(0L, begin - warm); k < end; ++k) {
      const float hz = tracker.call(k, N, sample);
      if (k >= begin && k >= m) f0[size_t(k - m)] = hz;
    }
  };
  std::vector<std::thread> workers;
  for (long p = 1; p < parts; ++p) workers.emplace_back(run, p);
  run(0);
  for (std::thread& w : workers) w.join();
  return f0;
}

void clean_pitch(std::vector<float>& f0, const config::FeatureConfig& c) {
  PitchCleaner cleaner(c);
  for (float v : f0) cleaner.push(v);
  cleaner.end_run();
  f0 = std::move(cleaner.out());
}

// ---- FeatureStream ----

struct FeatureStream::Impl {
  explicit Impl(const config::FeatureConfig& c) : c(c), mfcc(c), pitch(c), cleaner(c) {}
  const config::FeatureConfig c;
  MfccAnalysis mfcc;
  PitchTracker pitch;
  PitchCleaner cleaner;
  std::vector<float> samples;  // signal samples [base, base + samples.size())
  long base = 0;
  bool finished = false;
  int frames = -1;             // once finished: analysis_frames of the whole signal
  int mfcc_done = 0;           // MFCC frames computed
  long pitch_calls = 0;        // aubio calls made
  int f0_done = 0;             // F0 frames cleaned and final
  std::vector<float> cep;      // MFCC rows mfcc_done - cep.size() / K .. mfcc_done - 1 not yet paired
  int taken = 0;               // frames handed out

  long known() const { return base + long(samples.size()); }
  float at(long i) const { return samples[size_t(i - base)]; }
  void advance();
};

void FeatureStream::Impl::advance() {
  const long N = known();
  const int K = c.coefficients;
  const auto sample = [this](long i) { return at(i); };
  // MFCC frame t reads samples up to t * hop - window / 2 + window - 1.
  while (finished ? mfcc_done < frames : long(mfcc_done) * c.hop - c.window / 2 + c.window <= N) {
    cep.resize(cep.size() + size_t(K));
    mfcc.frame(mfcc_done++, N, sample, &cep[cep.size() - size_t(K)]);
  }
  // aubio call k reads samples up to first_sample(k) + hop - 1.
  const int m = pitch.delay_calls();
  while (finished ? pitch_calls < long(frames) + m : pitch.first_sample(pitch_calls) + c.hop <= N) {
    const float hz = pitch.call(pitch_calls, N, sample);
    if (pitch_calls++ >= m) cleaner.push(hz);
  }
  if (finished) cleaner.end_run();
  // What no later frame reads: before the next MFCC frame's first sample's predecessor and the
  // next aubio call's first sample.
  const long keep = std::min(long(mfcc_done) * c.hop - c.window / 2 - 1, pitch.first_sample(pitch_calls));
  if (keep - base > 65536) {
    samples.erase(samples.begin(), samples.begin() + (keep - base));
    base = keep;
  }
}

FeatureStream::FeatureStream(const config::FeatureConfig& c, std::string source) : source_(std::move(source)) {
  check(c, source_);
  impl_ = std::make_unique<Impl>(c);
}

FeatureStream::~FeatureStream() = default;

void FeatureStream::push(const float* samples, size_t n) {
  if (impl_->finished) throw std::logic_error("FeatureStream::push after finish");
  impl_->samples.insert(impl_->samples.end(), samples, samples + n);
  impl_->advance();
}

void FeatureStream::finish() {
  if (impl_->finished) return;
  impl_->finished = true;
  impl_->frames = analysis_frames(impl_->known(), impl_->c);
  impl_->advance();
}

long FeatureStream::samples() const { return impl_->known(); }
bool FeatureStream::finished() const { return impl_->finished; }

int FeatureStream::take(std::vector<float>& out) {
  Impl& s = *impl_;
  const int K = s.c.coefficients;
  std::vector<float>& f0 = s.cleaner.out();
  const int ready = std::min(s.taken + int(f0.size()), s.mfcc_done) - s.taken;
  for (int i = 0; i < ready; ++i) {
    for (int k = 0; k < K; ++k) {
      const float v = s.cep[size_t(i) * K + k];
      if (!std::isfinite(v)) {
        throw DataError(source_ + ": the MFCCs of frame " + std::to_string(s.taken + i) + " are not finite");
      }
      out.push_back(v);
    }
    out.push_back(f0[size_t(i)]);
  }
  s.cep.erase(s.cep.begin(), s.cep.begin() + long(size_t(ready) * K));
  f0.erase(f0.begin(), f0.begin() + ready);
  s.taken += ready;
  return ready;
}

long FeatureStream::lookahead_samples(const config::FeatureConfig& c) {
  // F0 frame t: aubio's call t + m reads up to sample (t + m + 1) hop - P - 1 = t hop + 3 buffer / 4 - 1,
  // and the cleaning waits for max(octave_window, min_voiced_frames - 1) frames after it.
  const long clean = std::max(std::max(0, c.octave_window), std::max(1, c.min_voiced_frames) - 1);
  const long f0 = clean * c.hop + 3 * c.pitch_buffer / 4;
  const long cep = c.window - c.window / 2;
  return std::max(f0, cep);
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
  // The pieces FeatureStream runs a frame at a time, here over the whole signal, F0 on every
  // core (the same values: pitch()); tests/stream_test.cpp checks both give the same bits.
  const std::vector<float> cep = mfcc(audio.samples, c, f.frames);
  std::vector<float> f0 = pitch(audio.samples, c, f.frames, int(std::max(1u, std::thread::hardware_concurrency())));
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
