// Measures of generated against real motion (what `gesturecl eval` reports beside the paper's
// classifier F1 and discriminator accuracies). Pure host arithmetic on windows of joint
// positions in cm: `Windows` is (windows, T, joints * 3) at `fps`, real and generated windows
// paired by index. Each measure states its unit.
#pragma once

#include <cstddef>
#include <vector>

namespace gesturecl::eval {

struct Windows {
  int count = 0, T = 0, values = 0;  // values: joints * 3
  double fps = 20;
  std::vector<float> x;              // (count, T, values)
  float at(int w, int t, int v) const { return x[(std::size_t(w) * T + t) * values + v]; }
};

// Per joint: the positional spread, sqrt(var x + var y + var z) over every frame (cm).
std::vector<double> joint_spread(const Windows& w);

// Speeds |p_t - p_{t-1}| * fps (cm/s), accelerations |p_t - 2 p_{t-1} + p_{t-2}| * fps^2 (cm/s^2)
// and jerks |third difference| * fps^3 (cm/s^3) of one joint, within windows.
std::vector<double> joint_speeds(const Windows& w, int joint);
std::vector<double> joint_accelerations(const Windows& w, int joint);
std::vector<double> joint_jerks(const Windows& w, int joint);

// The GENEA challenges' kinematic measures (genea_numerical_evaluations: average jerk and
// acceleration): the mean over every joint and every frame of |order-th difference| * fps^order
// (order 2: cm/s^2, order 3: cm/s^3).
double mean_joint_derivative(const Windows& w, int order);

// Whether a joint's velocity holds a spectral line at `hz` (a 100 fps output interleaving five
// 20 fps streams puts one at 20 Hz): Welch's estimate of the velocity's power (Hann windows of
// `fps` frames, 1 Hz bins, half overlapping, within each window of w; x, y and z summed), and
// the power of the bin at hz over the median of the bins 2 to 5 Hz either side. About 1 (or
// below) where there is no line. 0 when w has no window of a second.
double spectral_line(const Windows& w, int joint, double hz);

// Beat alignment in the field's form (beat consistency, Li et al. 2021; sigma 0.1 s as in
// BEAT): motion beats are the frames where the mean speed of two joints (the wrists) is a
// local minimum within +-50 ms that the motion around it, within +-250 ms, exceeds by twice its
// speed plus 5 cm/s (so that stillness and jitter of a few cm/s make no beats); the score is
// the mean over motion beats of exp(-d^2 / 2 sigma^2), d the distance to the nearest audio
// beat. Times in seconds from the window's start.
std::vector<double> speed_minima(const Windows& w, int window, int joint_a, int joint_b);
double beat_consistency(const std::vector<double>& motion_beats, const std::vector<double>& audio_beats,
                        double sigma = 0.1);
// The times (s) where labels (one sequence of frames at fps) turn to class c (not at frame 0).
std::vector<double> label_onsets(const std::vector<int>& labels, int c, double fps);

// Normalised histogram of values over `bins` equal bins of [0, top] (values above top land in
// the last bin).
std::vector<double> histogram(const std::vector<double>& values, int bins, double top);
// Hellinger distance of two normalised histograms: sqrt(1 - sum_i sqrt(p_i q_i)), in [0, 1].
double hellinger(const std::vector<double>& p, const std::vector<double>& q);
// eval's histograms of a measure: kHistogramBins bins up to histogram_top(real), 1.5x the real
// values' 99th percentile, for real and generated alike.
constexpr int kHistogramBins = 40;
double histogram_top(const std::vector<double>& real);
// The mean of values (0 for none).
double mean_of(const std::vector<double>& values);

// eq. 4 on held-out motion: the mean squared jump (cm^2) between the last frame of window i-1
// and the first of window i over the pairs flagged consecutive (consecutive[i] for i >= 1).
double continuity_jump(const Windows& w, const std::vector<bool>& consecutive);

// eq. 5 on held-out motion: the mean over frames, (tip, wrist) pairs and coordinates of the
// squared difference of generated and real fingertip-minus-wrist offsets (cm^2).
double finger_error(const Windows& generated, const Windows& real, const std::vector<int>& pairs);

// Phase structure of per-frame labels (windows, T), classes C: the share of frames per class,
// the mean duration of a run of one class (seconds, runs cut at window ends), and the
// transition matrix between different consecutive labels (row-normalised; a row without
// transitions is 0).
struct PhaseStructure {
  std::vector<double> share, mean_seconds;
  std::vector<double> transitions;  // (C, C)
};
PhaseStructure phase_structure(const std::vector<int>& labels, int windows, int T, int C, double fps);
// Total variation distance of the shares, and the mean absolute difference of the transitions.
double share_distance(const PhaseStructure& a, const PhaseStructure& b);
double transition_distance(const PhaseStructure& a, const PhaseStructure& b);

// The Fréchet distance between Gaussians fitted to two sets of feature rows (n, d):
// |mu_a - mu_b|^2 + tr(S_a + S_b - 2 (S_a^1/2 S_b S_a^1/2)^1/2).
double frechet_distance(const std::vector<double>& a, const std::vector<double>& b, int d);
// The kinematic features of the Fréchet distance of `gesturecl eval`: per frame (from the
// second of each window) the positions and velocities (cm/s) of the given joints, each divided
// by the real motion's deviation of that feature (so that cm and cm/s weigh alike).
void kinematic_features(const Windows& real, const Windows& generated, const std::vector<int>& joints,
                        std::vector<double>& real_rows, std::vector<double>& generated_rows, int& d);

}  // namespace gesturecl::eval
