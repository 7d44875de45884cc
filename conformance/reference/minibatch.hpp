// Reference minibatch discrimination (Salimans et al. 2016; paper eq. 2) in double precision.
// x (N, A), W (A, K*C): M = x W; o[i,k] = sum_{j != i} exp(-sum_c |M[i,k,c] - M[j,k,c]|);
// out (N, A + K) = concat(x, o). With groups G, the rows are G groups of N / G consecutive rows
// and the sum over j runs over i's own group only.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "conformance/random.hpp"
#include "conformance/reference/gemm.hpp"

namespace gesturecl::reference {

struct MinibatchShape {
  int N, A, K, C;
  int groups = 1;
  // The rows sample i is compared with: its group's, [first, last).
  int first(int i) const { return i / (N / groups) * (N / groups); }
  int last(int i) const { return first(i) + N / groups; }
};

inline std::vector<double> minibatch_forward(const MinibatchShape& s, const std::vector<double>& x,
                                             const std::vector<double>& W) {
  const int KC = s.K * s.C, width = s.A + s.K;
  std::vector<double> M(size_t(s.N) * KC);
  gemm(Form::NN, s.N, KC, s.A, 1.0, x, s.A, W, KC, 0.0, M, KC);
  std::vector<double> out(size_t(s.N) * width);
  for (int i = 0; i < s.N; ++i) {
    for (int a = 0; a < s.A; ++a) out[i * width + a] = x[i * s.A + a];
    for (int k = 0; k < s.K; ++k) {
      double o = 0.0;
      for (int j = s.first(i); j < s.last(i); ++j) {
        if (j == i) continue;
        double d = 0.0;
        for (int c = 0; c < s.C; ++c) d += std::fabs(M[i * KC + k * s.C + c] - M[j * KC + k * s.C + c]);
        o += std::exp(-d);
      }
      out[i * width + s.A + k] = o;
    }
  }
  return out;
}

struct MinibatchGrads {
  std::vector<double> dx, dW;
};

// dout (N, A + K). dM[i,k,c] = -sum_{j != i} (g_ik + g_jk) exp(-d_ijk) sign(M_ikc - M_jkc).
inline MinibatchGrads minibatch_backward(const MinibatchShape& s, const std::vector<double>& x,
                                         const std::vector<double>& W,
                                         const std::vector<double>& dout) {
  const int KC = s.K * s.C, width = s.A + s.K;
  std::vector<double> M(size_t(s.N) * KC);
  gemm(Form::NN, s.N, KC, s.A, 1.0, x, s.A, W, KC, 0.0, M, KC);
  std::vector<double> dM(size_t(s.N) * KC, 0.0);
  for (int i = 0; i < s.N; ++i) {
    for (int j = s.first(i); j < s.last(i); ++j) {
      if (j == i) continue;
      for (int k = 0; k < s.K; ++k) {
        double d = 0.0;
        for (int c = 0; c < s.C; ++c) d += std::fabs(M[i * KC + k * s.C + c] - M[j * KC + k * s.C + c]);
        const double w = (dout[i * width + s.A + k] + dout[j * width + s.A + k]) * std::exp(-d);
        for (int c = 0; c < s.C; ++c) {
          const double diff = M[i * KC + k * s.C + c] - M[j * KC + k * s.C + c];
          dM[i * KC + k * s.C + c] -= w * ((diff > 0) - (diff < 0));
        }
      }
    }
  }
  MinibatchGrads g;
  g.dW.assign(size_t(s.A) * KC, 0.0);
  gemm(Form::TN, s.A, KC, s.N, 1.0, x, s.A, dM, KC, 0.0, g.dW, KC);
  g.dx.assign(size_t(s.N) * s.A, 0.0);
  for (int i = 0; i < s.N; ++i)
    for (int a = 0; a < s.A; ++a) g.dx[i * s.A + a] = dout[i * width + a];
  gemm(Form::NT, s.N, s.A, KC, 1.0, dM, KC, W, KC, 1.0, g.dx, s.A);
  return g;
}

// Inputs x (N, A) away from the kinks of dM: the sign of M[i,k,c] - M[j,k,c] is the rounding's
// choice where the difference is within float rounding of 0 (float M is off by ~1e-6 at O(1)
// values), and a pair with a flipped sign moves dM[i,k,c] by 2 (g_i + g_j) exp(-d). Past a
// million compared pairs there are dozens of such pairs; past ten million the rows of x that have one (a
// difference below `margin` with a weight exp(-d) above 1e-4) are drawn again until none has.
// Below that, x is random_values(N * A, seed) as it is.
inline std::vector<double> minibatch_inputs(const MinibatchShape& s, const std::vector<double>& W,
                                            std::uint32_t seed, double margin = 4e-6) {
  const int KC = s.K * s.C;
  std::vector<double> x = random_values(size_t(s.N) * s.A, seed);
  const double pairs = double(s.N) * (s.N / s.groups) * s.K * s.C;
  for (std::uint32_t round = 1; round <= 20 && pairs > 1e7; ++round) {
    std::vector<double> M(size_t(s.N) * KC);
    gemm(Form::NN, s.N, KC, s.A, 1.0, x, s.A, W, KC, 0.0, M, KC);
    std::vector<bool> redraw(size_t(s.N), false);
    bool any = false;
    for (int i = 0; i < s.N; ++i)
      for (int j = i + 1; j < s.last(i); ++j)
        for (int k = 0; k < s.K; ++k) {
          double d = 0.0, closest = 1e300;
          for (int c = 0; c < s.C; ++c) {
            const double diff = std::fabs(M[i * KC + k * s.C + c] - M[j * KC + k * s.C + c]);
            d += diff;
            closest = std::min(closest, diff);
          }
          if (closest < margin && std::exp(-d) > 1e-4) {
            redraw[size_t(j)] = true;
            any = true;
          }
        }
    if (!any) break;
    for (int i = 0; i < s.N; ++i) {
      if (!redraw[size_t(i)]) continue;
      const std::vector<double> row = random_values(size_t(s.A), seed + 7919u * round + std::uint32_t(i));
      std::copy(row.begin(), row.end(), x.begin() + long(i) * s.A);
    }
  }
  return x;
}

}  // namespace gesturecl::reference
