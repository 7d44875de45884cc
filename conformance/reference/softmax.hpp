// Reference softmax over the C classes of each row, and its backward, double precision.
#pragma once

#include <cmath>
#include <vector>

namespace gesturecl::reference {

inline std::vector<double> softmax_forward(int rows, int C, const std::vector<double>& x) {
  std::vector<double> y(x.size());
  for (int r = 0; r < rows; ++r) {
    double m = x[r * C];
    for (int c = 1; c < C; ++c) m = std::max(m, x[r * C + c]);
    double s = 0.0;
    for (int c = 0; c < C; ++c) s += std::exp(x[r * C + c] - m);
    for (int c = 0; c < C; ++c) y[r * C + c] = std::exp(x[r * C + c] - m) / s;
  }
  return y;
}

// dx = y * (dy - sum_c dy * y)
inline std::vector<double> softmax_backward(int rows, int C, const std::vector<double>& y,
                                            const std::vector<double>& dy) {
  std::vector<double> dx(y.size());
  for (int r = 0; r < rows; ++r) {
    double dot = 0.0;
    for (int c = 0; c < C; ++c) dot += dy[r * C + c] * y[r * C + c];
    for (int c = 0; c < C; ++c) dx[r * C + c] = y[r * C + c] * (dy[r * C + c] - dot);
  }
  return dx;
}

}  // namespace gesturecl::reference
