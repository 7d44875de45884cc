// Reference Dense layer in double precision: y = f(x W^T + b), x (N, I), W (O, I), b (O);
// f in {linear, relu, sigmoid, tanh} (0..3, as nn::Activation).
#pragma once

#include <cmath>
#include <vector>

namespace gesturecl::reference {

inline double activate(int kind, double v) {
  if (kind == 1) return v > 0 ? v : 0.0;
  if (kind == 2) return 1.0 / (1.0 + std::exp(-v));
  if (kind == 3) return std::tanh(v);
  return v;
}

// Derivative from the output y = f(pre).
inline double activate_grad(int kind, double y) {
  if (kind == 1) return y > 0 ? 1.0 : 0.0;
  if (kind == 2) return y * (1.0 - y);
  if (kind == 3) return 1.0 - y * y;
  return 1.0;
}

inline std::vector<double> dense_forward(int N, int I, int O, const std::vector<double>& x,
                                         const std::vector<double>& W,
                                         const std::vector<double>& b, int kind) {
  std::vector<double> y(size_t(N) * O);
  for (int n = 0; n < N; ++n)
    for (int o = 0; o < O; ++o) {
      double s = b[o];
      for (int i = 0; i < I; ++i) s += x[n * I + i] * W[o * I + i];
      y[n * O + o] = activate(kind, s);
    }
  return y;
}

struct DenseGrads {
  std::vector<double> dx, dW, db;
};

inline DenseGrads dense_backward(int N, int I, int O, const std::vector<double>& x,
                                 const std::vector<double>& W, const std::vector<double>& y,
                                 const std::vector<double>& dy, int kind) {
  DenseGrads g{std::vector<double>(size_t(N) * I, 0.0), std::vector<double>(size_t(O) * I, 0.0),
               std::vector<double>(O, 0.0)};
  for (int n = 0; n < N; ++n)
    for (int o = 0; o < O; ++o) {
      const double d = dy[n * O + o] * activate_grad(kind, y[n * O + o]);
      g.db[o] += d;
      for (int i = 0; i < I; ++i) {
        g.dW[o * I + i] += d * x[n * I + i];
        g.dx[n * I + i] += d * W[o * I + i];
      }
    }
  return g;
}

}  // namespace gesturecl::reference
