// Reference losses in double precision, each returning the value and the gradient w.r.t. its
// input (the definitions of nn/layers/loss.hpp, written out directly).
#pragma once

#include <cmath>
#include <utility>
#include <vector>

namespace gesturecl::reference {

struct LossResult {
  double value = 0.0;
  std::vector<double> grad;
};

// Mean binary cross-entropy of sigmoid(z) against t, written the naive way (log of sigmoid):
// fine in double for the moderate logits the tests use.
inline LossResult bce_logits(const std::vector<double>& z, const std::vector<double>& t) {
  LossResult r{0.0, std::vector<double>(z.size())};
  const double n = static_cast<double>(z.size());
  for (size_t i = 0; i < z.size(); ++i) {
    const double p = 1.0 / (1.0 + std::exp(-z[i]));
    r.value += -(t[i] * std::log(p) + (1.0 - t[i]) * std::log(1.0 - p)) / n;
    r.grad[i] = (p - t[i]) / n;
  }
  return r;
}

inline LossResult mse(const std::vector<double>& p, const std::vector<double>& t) {
  LossResult r{0.0, std::vector<double>(p.size())};
  const double n = static_cast<double>(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    r.value += (p[i] - t[i]) * (p[i] - t[i]) / n;
    r.grad[i] = 2.0 * (p[i] - t[i]) / n;
  }
  return r;
}

// sum_r w_{y_r} (-log softmax(z_r)_{y_r}) / sum_r w_{y_r} over rows with y_r >= 0.
inline LossResult softmax_xent(int rows, int C, const std::vector<double>& z,
                               const std::vector<int>& y, const std::vector<double>& w) {
  LossResult r{0.0, std::vector<double>(z.size(), 0.0)};
  double denom = 0.0;
  for (int i = 0; i < rows; ++i) if (y[i] >= 0) denom += w.empty() ? 1.0 : w[y[i]];
  if (denom == 0.0) return r;
  for (int i = 0; i < rows; ++i) {
    if (y[i] < 0) continue;
    const double wi = w.empty() ? 1.0 : w[y[i]];
    double s = 0.0;
    for (int c = 0; c < C; ++c) s += std::exp(z[i * C + c]);
    r.value += wi * (std::log(s) - z[i * C + y[i]]) / denom;
    for (int c = 0; c < C; ++c)
      r.grad[i * C + c] = wi * (std::exp(z[i * C + c]) / s - (c == y[i] ? 1.0 : 0.0)) / denom;
  }
  return r;
}

// Mean over (B-1)*F of (x[0, b] - x[T-1, b-1])^2 for b = 1 .. B-1; x (T, B, F).
inline LossResult continuity(int T, int B, int F, const std::vector<double>& x) {
  LossResult r{0.0, std::vector<double>(x.size(), 0.0)};
  if (B < 2) return r;
  const double n = static_cast<double>((B - 1) * F);
  for (int b = 1; b < B; ++b)
    for (int f = 0; f < F; ++f) {
      const size_t first = size_t(b) * F + f, last = (size_t(T - 1) * B + b - 1) * F + f;
      const double d = x[first] - x[last];
      r.value += d * d / n;
      r.grad[first] += 2.0 * d / n;
      r.grad[last] -= 2.0 * d / n;
    }
  return r;
}

// Mean over R * P * 3 of ((x_tip - x_wrist) - (y_tip - y_wrist))^2; x, y (R, J3).
inline LossResult finger(int R, int J3, const std::vector<double>& x, const std::vector<double>& y,
                         const std::vector<std::pair<int, int>>& pairs) {
  LossResult res{0.0, std::vector<double>(x.size(), 0.0)};
  const double n = static_cast<double>(R) * pairs.size() * 3;
  for (int r = 0; r < R; ++r)
    for (const auto& [tip, wrist] : pairs)
      for (int c = 0; c < 3; ++c) {
        const int a = r * J3 + 3 * tip + c, b = r * J3 + 3 * wrist + c;
        const double d = (x[a] - x[b]) - (y[a] - y[b]);
        res.value += d * d / n;
        res.grad[a] += 2.0 * d / n;
        res.grad[b] -= 2.0 * d / n;
      }
  return res;
}

}  // namespace gesturecl::reference
