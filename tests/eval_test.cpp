// The measures of `gesturecl eval` (eval/motion_metrics.hpp) on inputs with a known answer:
// identical motion gives 0 distances and a spread ratio of 1, a damped copy its damping, a
// histogram shifted by one bin a Hellinger distance computed by hand, Gaussians a known
// Fréchet distance, labels with known runs their shares, durations and transitions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eval/motion_metrics.hpp"

namespace gesturecl {
namespace {

using eval::Windows;

Windows random_motion(int count, int T, int joints, unsigned seed) {
  Windows w;
  w.count = count;
  w.T = T;
  w.values = 3 * joints;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  w.x.resize(size_t(count) * T * w.values);
  for (int win = 0; win < count; ++win)
    for (int v = 0; v < w.values; ++v) {
      double p = 10 * n(rng);
      for (int t = 0; t < T; ++t) {
        p += n(rng);
        w.x[(size_t(win) * T + t) * w.values + v] = float(p);
      }
    }
  return w;
}

TEST(MotionMetrics, SpreadOfADampedCopy) {
  const Windows real = random_motion(6, 50, 4, 1);
  Windows damped = real;
  // Half the deviation around each coordinate's mean.
  for (int v = 0; v < real.values; ++v) {
    double mean = 0;
    for (int i = 0; i < real.count * real.T; ++i) mean += real.x[size_t(i) * real.values + v];
    mean /= real.count * real.T;
    for (int i = 0; i < real.count * real.T; ++i) {
      float& x = damped.x[size_t(i) * real.values + v];
      x = float(mean + 0.5 * (x - mean));
    }
  }
  const auto sr = eval::joint_spread(real), sd = eval::joint_spread(damped), same = eval::joint_spread(real);
  for (size_t j = 0; j < sr.size(); ++j) {
    EXPECT_NEAR(sd[j] / sr[j], 0.5, 1e-5);
    EXPECT_EQ(same[j], sr[j]);
  }
}

TEST(MotionMetrics, DifferencesOfAKnownPath) {
  // One joint moving along x as t^3 (cm) at 20 fps: speed, acceleration and jerk by hand.
  Windows w;
  w.count = 1;
  w.T = 6;
  w.values = 3;
  w.fps = 20;
  for (int t = 0; t < 6; ++t) w.x.insert(w.x.end(), {float(t * t * t), 0.0f, 0.0f});
  const auto v = eval::joint_speeds(w, 0), a = eval::joint_accelerations(w, 0), j = eval::joint_jerks(w, 0);
  ASSERT_EQ(v.size(), 5u);
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(j.size(), 3u);
  EXPECT_NEAR(v[0], 1 * 20.0, 1e-9);           // 1 - 0
  EXPECT_NEAR(v[4], (125 - 64) * 20.0, 1e-9);
  EXPECT_NEAR(a[0], (8 - 2 + 0) * 400.0, 1e-9);  // 8 - 2*1 + 0
  for (double x : j) EXPECT_NEAR(x, 6 * 8000.0, 1e-6) << "the third difference of t^3 is 6";
}

TEST(MotionMetrics, HellingerByHand) {
  const std::vector<double> values_a = {0.5, 1.5, 1.5, 2.5}, values_b = {1.5, 2.5, 2.5, 3.5};
  const auto p = eval::histogram(values_a, 4, 4.0), q = eval::histogram(values_b, 4, 4.0);
  EXPECT_EQ(p, (std::vector<double>{0.25, 0.5, 0.25, 0.0}));
  EXPECT_EQ(q, (std::vector<double>{0.0, 0.25, 0.5, 0.25}));
  const double bc = std::sqrt(0.5 * 0.25) + std::sqrt(0.25 * 0.5);
  EXPECT_NEAR(eval::hellinger(p, q), std::sqrt(1 - bc), 1e-12);
  EXPECT_EQ(eval::hellinger(p, p), 0.0);
  EXPECT_NEAR(eval::hellinger({1, 0}, {0, 1}), 1.0, 1e-12) << "disjoint";
  EXPECT_EQ(eval::histogram({9.0}, 4, 4.0)[3], 1.0) << "above the top: the last bin";
}

TEST(MotionMetrics, JumpsAndFingerError) {
  Windows w;
  w.count = 3;
  w.T = 2;
  w.values = 6;  // two joints
  w.x = {0, 0, 0, 1, 1, 1,  1, 1, 1, 2, 2, 2,     // window 0: frames 0, 1
         3, 1, 1, 2, 2, 2,  0, 0, 0, 0, 0, 0,     // window 1 starts 2 off in one value
         9, 9, 9, 9, 9, 9,  9, 9, 9, 9, 9, 9};    // window 2: not consecutive
  EXPECT_NEAR(eval::continuity_jump(w, {false, true, false}), 4.0 / 6, 1e-12);
  EXPECT_EQ(eval::continuity_jump(w, {false, false, false}), 0.0);
  Windows g = w;
  for (int t = 0; t < 6; ++t) g.x[size_t(t) * 6 + 3] += 2.0f;  // joint 1 moved 2 cm in x
  // Pair (tip 1, wrist 0): the offset differs by 2 in x only: (4 + 0 + 0) / 3.
  EXPECT_NEAR(eval::finger_error(g, w, {1, 0}), 4.0 / 3, 1e-6);
  EXPECT_EQ(eval::finger_error(w, w, {1, 0}), 0.0);
}

TEST(MotionMetrics, PhaseStructureOfKnownLabels) {
  // One window of 10 frames at 10 fps: 0 0 0 1 1 2 2 2 2 0.
  const std::vector<int> labels = {0, 0, 0, 1, 1, 2, 2, 2, 2, 0};
  const eval::PhaseStructure p = eval::phase_structure(labels, 1, 10, 3, 10.0);
  EXPECT_EQ(p.share, (std::vector<double>{0.4, 0.2, 0.4}));
  EXPECT_NEAR(p.mean_seconds[0], 0.2, 1e-12);  // runs of 3 and 1 frames
  EXPECT_NEAR(p.mean_seconds[1], 0.2, 1e-12);
  EXPECT_NEAR(p.mean_seconds[2], 0.4, 1e-12);
  EXPECT_EQ(p.transitions[0 * 3 + 1], 1.0);  // 0 -> 1
  EXPECT_EQ(p.transitions[1 * 3 + 2], 1.0);
  EXPECT_EQ(p.transitions[2 * 3 + 0], 1.0);
  EXPECT_EQ(eval::share_distance(p, p), 0.0);
  EXPECT_EQ(eval::transition_distance(p, p), 0.0);
  const eval::PhaseStructure q = eval::phase_structure(std::vector<int>(10, 0), 1, 10, 3, 10.0);
  EXPECT_NEAR(eval::share_distance(p, q), 0.6, 1e-12);
  EXPECT_NEAR(eval::transition_distance(p, q), 3.0 / 9, 1e-12);
}

TEST(MotionMetrics, FrechetDistanceOfKnownGaussians) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const int d = 3, rows = 20000;
  std::vector<double> a, shifted, scaled;
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < d; ++k) {
      const double x = n(rng);
      a.push_back(x);
      shifted.push_back(x + (k == 0 ? 2.0 : 0.0));
      scaled.push_back(2.0 * x);
    }
  EXPECT_NEAR(eval::frechet_distance(a, a, d), 0.0, 1e-9) << "identical";
  EXPECT_NEAR(eval::frechet_distance(a, shifted, d), 4.0, 1e-9) << "|mu_a - mu_b|^2, the same covariance";
  // N(0, S) against N(0, 4S): tr(S + 4S - 2 * 2S) = tr(S) = 3 (up to sampling).
  EXPECT_NEAR(eval::frechet_distance(a, scaled, d), 3.0, 0.1);
  // Kinematic features of identical motion: distance 0; of a damped copy: more.
  const Windows real = random_motion(4, 30, 2, 9);
  std::vector<double> fr, fg;
  int dims = 0;
  eval::kinematic_features(real, real, {0, 1}, fr, fg, dims);
  EXPECT_EQ(dims, 12);
  EXPECT_NEAR(eval::frechet_distance(fr, fg, dims), 0.0, 1e-9);
}

// One joint along x at 100 fps for 10 s: a slow sine (0.7 Hz, 10 cm), and the same with a
// period-5 sawtooth of 1 cm on top (five streams 0.25 cm apart, interleaved).
Windows sine_motion(bool sawtooth) {
  Windows w;
  w.count = 1;
  w.T = 1000;
  w.values = 3;
  w.fps = 100;
  for (int t = 0; t < w.T; ++t) {
    const double x = 10 * std::sin(2 * M_PI * 0.7 * t / 100.0) + (sawtooth ? 0.25 * (t % 5) : 0.0);
    w.x.insert(w.x.end(), {float(x), 0.0f, 0.0f});
  }
  return w;
}

TEST(MotionMetrics, ASpectralLineAtTwentyHertz) {
  const double smooth = eval::spectral_line(sine_motion(false), 0, 20.0), saw = eval::spectral_line(sine_motion(true), 0, 20.0);
  std::cout << "  20 Hz line: sine " << smooth << ", sine + sawtooth " << saw << "\n";
  EXPECT_LT(smooth, 2.0);
  EXPECT_GT(saw, 100.0);
  Windows short_one = sine_motion(false);
  short_one.T = 50;
  EXPECT_EQ(eval::spectral_line(short_one, 0, 20.0), 0.0) << "no window of a second";
}

// One empty window of T frames of `values` values at fps, to fill.
Windows one_window(int T, int values, double fps) {
  Windows w;
  w.count = 1;
  w.T = T;
  w.values = values;
  w.fps = fps;
  return w;
}

TEST(MotionMetrics, GeneaAveragesOverJoints) {
  // Two joints at 10 fps: one along x as t^2 (cm, t in frames), one still: acceleration
  // |2| * fps^2 for the first, 0 for the second; their mean over joints and frames is 100.
  Windows w = one_window(5, 6, 10);
  for (int t = 0; t < w.T; ++t) w.x.insert(w.x.end(), {float(t * t), 0, 0, 1, 1, 1});
  EXPECT_NEAR(eval::mean_joint_derivative(w, 2), 100.0, 1e-9);
  EXPECT_NEAR(eval::mean_joint_derivative(w, 3), 0.0, 1e-9);
}

TEST(MotionMetrics, BeatsOnPeaksAndLabelOnsets) {
  // Two wrists at 100 fps moving together, still (speed 0) at 1.0 s and 2.5 s and fast between.
  Windows w = one_window(400, 6, 100);
  double x = 0;
  for (int t = 0; t < w.T; ++t) {
    const double s = t / 100.0;
    const double speed = std::min(std::abs(s - 1.0), std::abs(s - 2.5)) * 200;  // cm/s
    x += speed / 100;
    w.x.insert(w.x.end(), {float(x), 0, 0, float(x), 0, 0});
  }
  const std::vector<double> beats = eval::speed_minima(w, 0, 0, 1);
  ASSERT_EQ(beats.size(), 2u) << "the two still moments, not the sequence's ends";
  EXPECT_NEAR(beats[0], 1.0, 0.02);
  EXPECT_NEAR(beats[1], 2.5, 0.02);
  // Audio beats at 1.0 and 2.6 s: exp(0) and exp(-0.1^2 / 0.02).
  EXPECT_NEAR(eval::beat_consistency({1.0, 2.5}, {1.0, 2.6}), 0.5 * (1 + std::exp(-0.5)), 1e-3);
  EXPECT_EQ(eval::beat_consistency({}, {1.0}), 0.0);
  EXPECT_EQ(eval::label_onsets({1, 1, 0, 1, 1, 2, 1}, 1, 10.0), (std::vector<double>{0.3, 0.6}));
}

}  // namespace
}  // namespace gesturecl
