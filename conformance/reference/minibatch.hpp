// Reference minibatch discrimination (Salimans et al. 2016; paper eq. 2) in double precision.
// x (N, A), W (A, K*C): M = x W; o[i,k] = sum_{j != i} exp(-sum_c |M[i,k,c] - M[j,k,c]|);
// out (N, A + K) = concat(x, o).
#pragma once

#include <cmath>
#include <vector>

#include "conformance/reference/gemm.hpp"

namespace gesturecl::reference {

struct MinibatchShape {
  int N, A, K, C;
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
      for (int j = 0; j < s.N; ++j) {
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
    for (int j = 0; j < s.N; ++j) {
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

}  // namespace gesturecl::reference
