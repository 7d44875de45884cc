#include "eval/motion_metrics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gesturecl::eval {

namespace {

double norm3(const Windows& w, int win, int t, int joint, int order) {
  // The order-th backward difference of joint's position at frame t.
  static const double c[4][4] = {{1, 0, 0, 0}, {1, -1, 0, 0}, {1, -2, 1, 0}, {1, -3, 3, -1}};
  double s2 = 0;
  for (int k = 0; k < 3; ++k) {
    double d = 0;
    for (int i = 0; i <= order; ++i) d += c[order][i] * w.at(win, t - i, 3 * joint + k);
    s2 += d * d;
  }
  return std::sqrt(s2);
}

std::vector<double> differences(const Windows& w, int joint, int order) {
  std::vector<double> out;
  const double scale = std::pow(w.fps, order);
  for (int win = 0; win < w.count; ++win)
    for (int t = order; t < w.T; ++t) out.push_back(norm3(w, win, t, joint, order) * scale);
  return out;
}

// The symmetric square root of a positive semi-definite matrix (negative eigenvalues from
// rounding clipped to 0).
Eigen::MatrixXd sqrt_psd(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  const Eigen::VectorXd v = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * v.asDiagonal() * es.eigenvectors().transpose();
}

void mean_cov(const std::vector<double>& rows, int d, Eigen::VectorXd& mu, Eigen::MatrixXd& cov) {
  const long n = long(rows.size()) / d;
  if (n < 2) throw std::invalid_argument("Fréchet distance: fewer than 2 rows");
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> x(rows.data(), n, d);
  mu = x.colwise().mean().transpose();
  const Eigen::MatrixXd c = x.rowwise() - mu.transpose();
  cov = c.transpose() * c / double(n - 1);
}

}  // namespace

std::vector<double> joint_spread(const Windows& w) {
  const int J = w.values / 3;
  std::vector<double> out(static_cast<std::size_t>(J));
  const double n = double(w.count) * w.T;
  for (int j = 0; j < J; ++j) {
    double var = 0;
    for (int k = 0; k < 3; ++k) {
      double s = 0, s2 = 0;
      for (int win = 0; win < w.count; ++win)
        for (int t = 0; t < w.T; ++t) {
          const double v = w.at(win, t, 3 * j + k);
          s += v;
          s2 += v * v;
        }
      var += std::max(0.0, s2 / n - (s / n) * (s / n));
    }
    out[size_t(j)] = std::sqrt(var);
  }
  return out;
}

std::vector<double> joint_speeds(const Windows& w, int joint) { return differences(w, joint, 1); }
std::vector<double> joint_accelerations(const Windows& w, int joint) { return differences(w, joint, 2); }
std::vector<double> joint_jerks(const Windows& w, int joint) { return differences(w, joint, 3); }

double mean_joint_derivative(const Windows& w, int order) {
  double s = 0;
  long n = 0;
  for (int j = 0; j < w.values / 3; ++j)
    for (double v : differences(w, j, order)) {
      s += v;
      ++n;
    }
  return n ? s / double(n) : 0.0;
}

double spectral_line(const Windows& w, int joint, double hz) {
  const int L = int(std::lround(w.fps));  // one second: 1 Hz bins
  const int top = int(std::lround(hz)) + 5;
  if (L < 4 || top >= L / 2) throw std::invalid_argument("spectral_line: " + std::to_string(hz) + " Hz at " + std::to_string(w.fps) + " fps");
  std::vector<double> power(size_t(top + 1), 0.0);
  std::vector<double> hann(static_cast<size_t>(L));
  for (int i = 0; i < L; ++i) hann[size_t(i)] = 0.5 - 0.5 * std::cos(2 * M_PI * i / L);
  int segments = 0;
  for (int win = 0; win < w.count; ++win)
    for (int start = 1; start + L <= w.T; start += L / 2) {
      ++segments;
      for (int k = 0; k < 3; ++k)
        for (int f = 0; f <= top; ++f) {
          double re = 0, im = 0;
          for (int i = 0; i < L; ++i) {
            const int t = start + i;
            const double v = (w.at(win, t, 3 * joint + k) - w.at(win, t - 1, 3 * joint + k)) * hann[size_t(i)];
            re += v * std::cos(2 * M_PI * f * i / L);
            im -= v * std::sin(2 * M_PI * f * i / L);
          }
          power[size_t(f)] += re * re + im * im;
        }
    }
  if (segments == 0) return 0.0;
  const int at = int(std::lround(hz));
  std::vector<double> around;
  for (int d = 2; d <= 5; ++d) {
    around.push_back(power[size_t(at - d)]);
    around.push_back(power[size_t(at + d)]);
  }
  std::nth_element(around.begin(), around.begin() + long(around.size() / 2), around.end());
  const double median = 0.5 * (around[around.size() / 2] + *std::max_element(around.begin(), around.begin() + long(around.size() / 2)));
  return median > 0 ? power[size_t(at)] / median : (power[size_t(at)] > 0 ? 1e30 : 0.0);
}

std::vector<double> speed_minima(const Windows& w, int win, int ja, int jb) {
  std::vector<double> speed(size_t(std::max(w.T, 1)), 0.0);
  for (int t = 1; t < w.T; ++t) speed[size_t(t)] = 0.5 * (norm3(w, win, t, ja, 1) + norm3(w, win, t, jb, 1)) * w.fps;
  if (w.T > 1) speed[0] = speed[1];
  const int near = std::max(1, int(std::lround(0.05 * w.fps))), around = std::max(near, int(std::lround(0.25 * w.fps)));
  std::vector<double> beats;
  for (int t = 1; t + 1 < w.T; ++t) {
    bool minimum = true;
    for (int d = -near; d <= near && minimum; ++d) {
      const int u = t + d;
      if (u >= 0 && u < w.T && u != t) minimum = speed[size_t(t)] < speed[size_t(u)] || (speed[size_t(t)] == speed[size_t(u)] && u > t);
    }
    if (!minimum) continue;
    double before = 0, after = 0;
    for (int u = std::max(0, t - around); u < t; ++u) before = std::max(before, speed[size_t(u)]);
    for (int u = t + 1; u <= std::min(w.T - 1, t + around); ++u) after = std::max(after, speed[size_t(u)]);
    const double need = 2 * speed[size_t(t)] + 5.0;
    if (before >= need || after >= need) beats.push_back(t / w.fps);
  }
  return beats;
}

double beat_consistency(const std::vector<double>& motion, const std::vector<double>& audio, double sigma) {
  if (motion.empty() || audio.empty()) return 0.0;
  double s = 0;
  for (double m : motion) {
    double d = 1e300;
    for (double a : audio) d = std::min(d, std::abs(m - a));
    s += std::exp(-d * d / (2 * sigma * sigma));
  }
  return s / double(motion.size());
}

std::vector<double> label_onsets(const std::vector<int>& labels, int c, double fps) {
  std::vector<double> out;
  for (size_t t = 0; t < labels.size(); ++t)
    if (t > 0 && labels[t] == c && labels[t - 1] != c) out.push_back(double(t) / fps);
  return out;
}

std::vector<double> histogram(const std::vector<double>& values, int bins, double top) {
  std::vector<double> h(size_t(bins), 0.0);
  if (values.empty() || !(top > 0)) return h;
  for (double v : values) {
    const int b = std::clamp(int(v / top * bins), 0, bins - 1);
    h[size_t(b)] += 1.0;
  }
  for (double& x : h) x /= double(values.size());
  return h;
}

double histogram_top(const std::vector<double>& real) {
  if (real.empty()) return 0.0;
  std::vector<double> v = real;
  const size_t k = size_t(0.99 * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return 1.5 * v[k];
}

double mean_of(const std::vector<double>& values) {
  double s = 0;
  for (double x : values) s += x;
  return values.empty() ? 0.0 : s / double(values.size());
}

double hellinger(const std::vector<double>& p, const std::vector<double>& q) {
  if (p.size() != q.size()) throw std::invalid_argument("Hellinger distance: histograms of different sizes");
  double bc = 0;
  for (size_t i = 0; i < p.size(); ++i) bc += std::sqrt(p[i] * q[i]);
  return std::sqrt(std::max(0.0, 1.0 - bc));
}

double continuity_jump(const Windows& w, const std::vector<bool>& consecutive) {
  double s = 0;
  long n = 0;
  for (int i = 1; i < w.count; ++i) {
    if (!consecutive[size_t(i)]) continue;
    for (int v = 0; v < w.values; ++v) {
      const double d = w.at(i, 0, v) - w.at(i - 1, w.T - 1, v);
      s += d * d;
    }
    n += w.values;
  }
  return n ? s / double(n) : 0.0;
}

double finger_error(const Windows& g, const Windows& r, const std::vector<int>& pairs) {
  double s = 0;
  long n = 0;
  for (int win = 0; win < g.count; ++win)
    for (int t = 0; t < g.T; ++t)
      for (size_t p = 0; p + 1 < pairs.size(); p += 2)
        for (int k = 0; k < 3; ++k) {
          const double og = g.at(win, t, 3 * pairs[p] + k) - g.at(win, t, 3 * pairs[p + 1] + k);
          const double orr = r.at(win, t, 3 * pairs[p] + k) - r.at(win, t, 3 * pairs[p + 1] + k);
          s += (og - orr) * (og - orr);
          ++n;
        }
  return n ? s / double(n) : 0.0;
}

PhaseStructure phase_structure(const std::vector<int>& labels, int windows, int T, int C, double fps) {
  PhaseStructure p;
  p.share.assign(size_t(C), 0.0);
  p.mean_seconds.assign(size_t(C), 0.0);
  p.transitions.assign(size_t(C) * C, 0.0);
  std::vector<double> runs(size_t(C), 0.0), run_frames(size_t(C), 0.0);
  long total = 0;
  for (int w = 0; w < windows; ++w) {
    int start = 0;
    for (int t = 0; t < T; ++t) {
      const int c = labels[size_t(w) * T + t];
      if (c < 0 || c >= C) continue;
      p.share[size_t(c)] += 1;
      ++total;
      const bool last = t + 1 == T || labels[size_t(w) * T + t + 1] != c;
      if (last) {
        runs[size_t(c)] += 1;
        run_frames[size_t(c)] += t + 1 - start;
        start = t + 1;
        if (t + 1 < T) {
          const int next = labels[size_t(w) * T + t + 1];
          if (next >= 0 && next < C) p.transitions[size_t(c) * C + next] += 1;
        }
      }
    }
  }
  for (int c = 0; c < C; ++c) {
    if (total) p.share[size_t(c)] /= double(total);
    if (runs[size_t(c)] > 0) p.mean_seconds[size_t(c)] = run_frames[size_t(c)] / runs[size_t(c)] / fps;
    double row = 0;
    for (int d = 0; d < C; ++d) row += p.transitions[size_t(c) * C + d];
    if (row > 0)
      for (int d = 0; d < C; ++d) p.transitions[size_t(c) * C + d] /= row;
  }
  return p;
}

double share_distance(const PhaseStructure& a, const PhaseStructure& b) {
  double s = 0;
  for (size_t i = 0; i < a.share.size(); ++i) s += std::abs(a.share[i] - b.share[i]);
  return 0.5 * s;
}

double transition_distance(const PhaseStructure& a, const PhaseStructure& b) {
  double s = 0;
  for (size_t i = 0; i < a.transitions.size(); ++i) s += std::abs(a.transitions[i] - b.transitions[i]);
  return a.transitions.empty() ? 0.0 : s / double(a.transitions.size());
}

double frechet_distance(const std::vector<double>& a, const std::vector<double>& b, int d) {
  Eigen::VectorXd ma, mb;
  Eigen::MatrixXd sa, sb;
  mean_cov(a, d, ma, sa);
  mean_cov(b, d, mb, sb);
  const Eigen::MatrixXd ra = sqrt_psd(sa);
  const Eigen::MatrixXd cross = sqrt_psd(ra * sb * ra);
  return std::max(0.0, (ma - mb).squaredNorm() + (sa + sb - 2.0 * cross).trace());
}

void kinematic_features(const Windows& real, const Windows& gen, const std::vector<int>& joints,
                        std::vector<double>& real_rows, std::vector<double>& gen_rows, int& d) {
  d = int(joints.size()) * 6;
  const auto rows = [&](const Windows& w, std::vector<double>& out) {
    out.clear();
    for (int win = 0; win < w.count; ++win)
      for (int t = 1; t < w.T; ++t)
        for (int j : joints) {
          for (int k = 0; k < 3; ++k) out.push_back(w.at(win, t, 3 * j + k));
          for (int k = 0; k < 3; ++k) out.push_back((w.at(win, t, 3 * j + k) - w.at(win, t - 1, 3 * j + k)) * w.fps);
        }
  };
  rows(real, real_rows);
  rows(gen, gen_rows);
  const size_t n = real_rows.size() / size_t(d);
  for (int f = 0; f < d; ++f) {
    double s = 0, s2 = 0;
    for (size_t r = 0; r < n; ++r) {
      s += real_rows[r * d + f];
      s2 += real_rows[r * d + f] * real_rows[r * d + f];
    }
    const double sd = std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n)));
    const double scale = sd > 1e-9 ? 1.0 / sd : 1.0;
    for (size_t r = 0; r < n; ++r) real_rows[r * d + f] *= scale;
    for (size_t r = 0; r < gen_rows.size() / size_t(d); ++r) gen_rows[r * d + f] *= scale;
  }
}

}  // namespace gesturecl::eval
