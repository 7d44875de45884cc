// Reference sequence helpers (the definitions of nn/ops/sequence_ops.hpp) and their backward
// passes, double precision. Sequences are (T, B, F) with BF = B * F values per step.
#pragma once

#include <vector>

namespace gesturecl::reference {

inline std::vector<double> frame_offsets(int T, int BF, const std::vector<double>& x) {
  std::vector<double> out(size_t(T) * BF, 0.0);
  for (int t = 1; t < T; ++t)
    for (int i = 0; i < BF; ++i) out[t * BF + i] = x[t * BF + i] - x[(t - 1) * BF + i];
  return out;
}

// The transpose of frame_offsets: each x[t] enters out[t] with + and out[t+1] with -.
inline std::vector<double> frame_offsets_backward(int T, int BF, const std::vector<double>& dy) {
  std::vector<double> dx(size_t(T) * BF, 0.0);
  for (int t = 1; t < T; ++t)
    for (int i = 0; i < BF; ++i) {
      dx[t * BF + i] += dy[t * BF + i];
      dx[(t - 1) * BF + i] -= dy[t * BF + i];
    }
  return dx;
}

inline std::vector<double> gather_columns(int R, int F_in, const std::vector<int>& index,
                                          const std::vector<double>& x) {
  const int F_out = static_cast<int>(index.size());
  std::vector<double> out(size_t(R) * F_out);
  for (int r = 0; r < R; ++r)
    for (int k = 0; k < F_out; ++k) out[r * F_out + k] = x[r * F_in + index[k]];
  return out;
}

inline std::vector<double> scatter_columns(int R, int F_in, const std::vector<int>& index,
                                           const std::vector<double>& dy) {
  const int F_out = static_cast<int>(index.size());
  std::vector<double> dx(size_t(R) * F_in, 0.0);
  for (int r = 0; r < R; ++r)
    for (int k = 0; k < F_out; ++k) dx[r * F_in + index[k]] += dy[r * F_out + k];
  return dx;
}

inline std::vector<double> reverse_time(int T, int BF, const std::vector<double>& x) {
  std::vector<double> out(x.size());
  for (int t = 0; t < T; ++t)
    for (int i = 0; i < BF; ++i) out[t * BF + i] = x[(T - 1 - t) * BF + i];
  return out;
}

inline std::vector<double> select_step(int t, int BF, const std::vector<double>& x) {
  return std::vector<double>(x.begin() + size_t(t) * BF, x.begin() + size_t(t + 1) * BF);
}

inline std::vector<double> select_step_backward(int t, int T, int BF, const std::vector<double>& dy) {
  std::vector<double> dx(size_t(T) * BF, 0.0);
  for (int i = 0; i < BF; ++i) dx[t * BF + i] = dy[i];
  return dx;
}

// out (D1, D0, F) = x (D0, D1, F).
inline std::vector<double> swap_leading_axes(int D0, int D1, int F, const std::vector<double>& x) {
  std::vector<double> out(x.size());
  for (int i = 0; i < D0; ++i)
    for (int j = 0; j < D1; ++j)
      for (int f = 0; f < F; ++f) out[(size_t(j) * D0 + i) * F + f] = x[(size_t(i) * D1 + j) * F + f];
  return out;
}

// out[r, c] = x[r, c] * scale[c]; linear, so its backward is the same map of dy.
inline std::vector<double> scale_columns(int R, int F, const std::vector<double>& scale, const std::vector<double>& x) {
  std::vector<double> out(size_t(R) * F);
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < F; ++c) out[size_t(r) * F + c] = x[size_t(r) * F + c] * scale[size_t(c)];
  return out;
}

}  // namespace gesturecl::reference
