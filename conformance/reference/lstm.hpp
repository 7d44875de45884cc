// Reference LSTM (PyTorch's equations and gate order i, f, g, o) with Keras-style input and
// recurrent dropout masks, forward and backward through time, in double precision.
//   a = W_ih (x_t * m_x) + b_ih + W_hh (h_{t-1} * m_h) + b_hh
//   i, f, o = sigmoid(a_i, a_f, a_o); g = tanh(a_g); c_t = f c_{t-1} + i g; h_t = o tanh(c_t)
// reverse = true runs t = T-1 .. 0 (the reverse direction of a bidirectional LSTM).
#pragma once

#include <cmath>
#include <vector>

#include "conformance/reference/rnn_common.hpp"

namespace gesturecl::reference {

struct LstmResult {
  std::vector<double> out;   // (T, B, H)
  std::vector<double> h_n;   // (B, H)
  std::vector<double> c_n;   // (B, H)
  std::vector<double> gates; // (T, B, 4H) activated i, f, g, o (for backward)
  std::vector<double> c;     // (T, B, H)
};

inline double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// h0, c0 (B, H); empty means zeros.
inline LstmResult lstm_forward(const RnnShape& s, const RnnParams& p, const std::vector<double>& x,
                               const std::vector<double>& h0, const std::vector<double>& c0,
                               const RnnMasks& masks, bool reverse) {
  const int T = s.T, B = s.B, I = s.I, H = s.H, G = 4 * H;
  LstmResult r;
  r.out.assign(size_t(T) * B * H, 0.0);
  r.gates.assign(size_t(T) * B * G, 0.0);
  r.c.assign(size_t(T) * B * H, 0.0);
  std::vector<double> h = h0.empty() ? std::vector<double>(size_t(B) * H, 0.0) : h0;
  std::vector<double> c = c0.empty() ? std::vector<double>(size_t(B) * H, 0.0) : c0;
  for (int step = 0; step < T; ++step) {
    const int t = reverse ? T - 1 - step : step;
    std::vector<double> h_new(size_t(B) * H), c_new(size_t(B) * H);
    for (int b = 0; b < B; ++b) {
      std::vector<double> a(G);
      for (int g = 0; g < G; ++g) {
        double sum = p.b_ih[g] + p.b_hh[g];
        for (int i = 0; i < I; ++i)
          sum += p.w_ih[g * I + i] * x[(t * B + b) * I + i] * mask_at(masks.x, b * I + i);
        for (int k = 0; k < H; ++k)
          sum += p.w_hh[g * H + k] * h[b * H + k] * mask_at(masks.h, b * H + k);
        a[g] = sum;
      }
      for (int j = 0; j < H; ++j) {
        const double ig = sigmoid(a[j]), fg = sigmoid(a[H + j]);
        const double gg = std::tanh(a[2 * H + j]), og = sigmoid(a[3 * H + j]);
        const double cn = fg * c[b * H + j] + ig * gg;
        c_new[b * H + j] = cn;
        h_new[b * H + j] = og * std::tanh(cn);
        double* gates = &r.gates[(t * B + b) * G];
        gates[j] = ig;
        gates[H + j] = fg;
        gates[2 * H + j] = gg;
        gates[3 * H + j] = og;
      }
    }
    h = h_new;
    c = c_new;
    for (int i = 0; i < B * H; ++i) {
      r.out[t * B * H + i] = h[i];
      r.c[t * B * H + i] = c[i];
    }
  }
  r.h_n = h;
  r.c_n = c;
  return r;
}

// dout (T, B, H), dh_n and dc_n (B, H); empty means zero. Returns every gradient.
inline RnnGrads lstm_backward(const RnnShape& s, const RnnParams& p, const std::vector<double>& x,
                              const std::vector<double>& h0, const std::vector<double>& c0,
                              const RnnMasks& masks, bool reverse, const LstmResult& fwd,
                              const std::vector<double>& dout, const std::vector<double>& dh_n,
                              const std::vector<double>& dc_n) {
  const int T = s.T, B = s.B, I = s.I, H = s.H, G = 4 * H;
  RnnGrads d;
  d.dx.assign(size_t(T) * B * I, 0.0);
  d.dw_ih.assign(size_t(G) * I, 0.0);
  d.dw_hh.assign(size_t(G) * H, 0.0);
  d.db_ih.assign(G, 0.0);
  d.db_hh.assign(G, 0.0);
  std::vector<double> dh_next = dh_n.empty() ? std::vector<double>(size_t(B) * H, 0.0) : dh_n;
  std::vector<double> dc_next = dc_n.empty() ? std::vector<double>(size_t(B) * H, 0.0) : dc_n;
  const std::vector<double> zeros(size_t(B) * H, 0.0);
  for (int step = T - 1; step >= 0; --step) {
    const int t = reverse ? T - 1 - step : step;
    const int t_prev = reverse ? t + 1 : t - 1;
    const double* h_prev = step == 0 ? (h0.empty() ? zeros.data() : h0.data()) : &fwd.out[t_prev * B * H];
    const double* c_prev = step == 0 ? (c0.empty() ? zeros.data() : c0.data()) : &fwd.c[t_prev * B * H];
    std::vector<double> dh_prev(size_t(B) * H, 0.0), dc_prev(size_t(B) * H, 0.0);
    for (int b = 0; b < B; ++b) {
      const double* gates = &fwd.gates[(t * B + b) * G];
      std::vector<double> da(G);
      for (int j = 0; j < H; ++j) {
        const double ig = gates[j], fg = gates[H + j], gg = gates[2 * H + j], og = gates[3 * H + j];
        const double dh = (dout.empty() ? 0.0 : dout[(t * B + b) * H + j]) + dh_next[b * H + j];
        const double tc = std::tanh(fwd.c[(t * B + b) * H + j]);
        const double dc = dc_next[b * H + j] + dh * og * (1.0 - tc * tc);
        da[j] = dc * gg * ig * (1.0 - ig);
        da[H + j] = dc * c_prev[b * H + j] * fg * (1.0 - fg);
        da[2 * H + j] = dc * ig * (1.0 - gg * gg);
        da[3 * H + j] = dh * tc * og * (1.0 - og);
        dc_prev[b * H + j] = dc * fg;
      }
      rnn_backward_products(s, p, x, masks, t, b, da, da, h_prev, d, dh_prev);
    }
    dh_next = dh_prev;
    dc_next = dc_prev;
  }
  d.dh0 = dh_next;
  d.dc0 = dc_next;
  return d;
}

}  // namespace gesturecl::reference
