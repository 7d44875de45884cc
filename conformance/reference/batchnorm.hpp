// Reference batch normalisation per feature over the R rows of x (R, F), double precision.
// Training: batch mean and biased variance; inference: given running statistics.
#pragma once

#include <cmath>
#include <vector>

namespace gesturecl::reference {

struct BatchNormStats {
  std::vector<double> mean, var;  // (F)
};

inline BatchNormStats batch_stats(int R, int F, const std::vector<double>& x) {
  BatchNormStats s{std::vector<double>(F, 0.0), std::vector<double>(F, 0.0)};
  for (int f = 0; f < F; ++f) {
    for (int r = 0; r < R; ++r) s.mean[f] += x[r * F + f];
    s.mean[f] /= R;
    for (int r = 0; r < R; ++r) s.var[f] += (x[r * F + f] - s.mean[f]) * (x[r * F + f] - s.mean[f]);
    s.var[f] /= R;
  }
  return s;
}

// y = gamma (x - mean) / sqrt(var + eps) + beta with the given statistics.
inline std::vector<double> batchnorm_forward(int R, int F, const std::vector<double>& x,
                                             const std::vector<double>& gamma,
                                             const std::vector<double>& beta,
                                             const BatchNormStats& s, double eps) {
  std::vector<double> y(x.size());
  for (int r = 0; r < R; ++r)
    for (int f = 0; f < F; ++f)
      y[r * F + f] = gamma[f] * (x[r * F + f] - s.mean[f]) / std::sqrt(s.var[f] + eps) + beta[f];
  return y;
}

struct BatchNormGrads {
  std::vector<double> dx, dgamma, dbeta;
};

// training: the statistics are the batch's own (they depend on x); else constants.
inline BatchNormGrads batchnorm_backward(int R, int F, const std::vector<double>& x,
                                         const std::vector<double>& gamma,
                                         const BatchNormStats& s, double eps,
                                         const std::vector<double>& dy, bool training) {
  BatchNormGrads g{std::vector<double>(x.size()), std::vector<double>(F, 0.0), std::vector<double>(F, 0.0)};
  for (int f = 0; f < F; ++f) {
    const double inv = 1.0 / std::sqrt(s.var[f] + eps);
    for (int r = 0; r < R; ++r) {
      g.dbeta[f] += dy[r * F + f];
      g.dgamma[f] += dy[r * F + f] * (x[r * F + f] - s.mean[f]) * inv;
    }
    for (int r = 0; r < R; ++r) {
      const double xhat = (x[r * F + f] - s.mean[f]) * inv;
      g.dx[r * F + f] = training
          ? gamma[f] * inv / R * (R * dy[r * F + f] - g.dbeta[f] - xhat * g.dgamma[f])
          : gamma[f] * inv * dy[r * F + f];
    }
  }
  return g;
}

}  // namespace gesturecl::reference
