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

// The products of one backward step of sequence b at time t, shared by the LSTM and GRU
// references. dxa and dha (both G*H) are the gradients of the input and recurrent
// pre-activations (the same vector for the LSTM). Accumulates dW_ih, dW_hh, db_ih, db_hh,
// dx[t, b] and dh_prev[b]; the products saw x_t * m_x and h_{t-1} * m_h.
inline void rnn_backward_products(const RnnShape& s, const RnnParams& p,
                                  const std::vector<double>& x, const RnnMasks& masks, int t,
                                  int b, const std::vector<double>& dxa,
                                  const std::vector<double>& dha, const double* h_prev,
                                  RnnGrads& d, std::vector<double>& dh_prev) {
  const int I = s.I, H = s.H, B = s.B, G = static_cast<int>(dxa.size());
  for (int g = 0; g < G; ++g) {
    d.db_ih[g] += dxa[g];
    d.db_hh[g] += dha[g];
    for (int i = 0; i < I; ++i) {
      const double mx = mask_at(masks.x, b * I + i);
      d.dw_ih[g * I + i] += dxa[g] * x[(t * B + b) * I + i] * mx;
      d.dx[(t * B + b) * I + i] += dxa[g] * p.w_ih[g * I + i] * mx;
    }
    for (int k = 0; k < H; ++k) {
      const double mh = mask_at(masks.h, b * H + k);
      d.dw_hh[g * H + k] += dha[g] * h_prev[b * H + k] * mh;
      dh_prev[b * H + k] += dha[g] * p.w_hh[g * H + k] * mh;
    }
  }
}

}  // namespace gesturecl::reference
