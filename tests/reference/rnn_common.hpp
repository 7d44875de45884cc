// Types shared by the recurrent references (lstm.hpp, gru.hpp, bilstm.hpp): double precision,
// time-major (T, B, F) sequences, PyTorch parameter layout.
#pragma once

#include <vector>

namespace gesturecl::reference {

struct RnnShape {
  int T, B, I, H;
};

// weight_ih (G*H, I), weight_hh (G*H, H), bias_ih (G*H), bias_hh (G*H).
struct RnnParams {
  std::vector<double> w_ih, w_hh, b_ih, b_hh;
};

// Keras dropout masks: x (B, I) and h (B, H), fixed over time; empty means no dropout.
struct RnnMasks {
  std::vector<double> x, h;
};

struct RnnGrads {
  std::vector<double> dx, dw_ih, dw_hh, db_ih, db_hh, dh0, dc0;
};

inline double mask_at(const std::vector<double>& mask, int index) {
  return mask.empty() ? 1.0 : mask[index];
}

}  // namespace gesturecl::reference
