// Reference GRU in PyTorch's form (gate order r, z, n) with Keras-style dropout masks, forward
// and backward through time, in double precision.
//   xa = W_ih (x_t * m_x) + b_ih;  ha = W_hh (h_{t-1} * m_h) + b_hh
//   r = sigmoid(xa_r + ha_r); z = sigmoid(xa_z + ha_z); n = tanh(xa_n + r * ha_n)
//   h_t = (1 - z) n + z h_{t-1}          (the undropped h_{t-1}, as Keras)
#pragma once

#include <cmath>
#include <vector>

#include "conformance/reference/lstm.hpp"  // sigmoid
#include "conformance/reference/rnn_common.hpp"

namespace gesturecl::reference {

struct GruResult {
  std::vector<double> out;    // (T, B, H)
  std::vector<double> h_n;    // (B, H)
  std::vector<double> gates;  // (T, B, 3H) r, z, n
  std::vector<double> ha_n;   // (T, B, H) W_hn h + b_hn
};

inline GruResult gru_forward(const RnnShape& s, const RnnParams& p, const std::vector<double>& x,
                             const std::vector<double>& h0, const RnnMasks& masks, bool reverse) {
  const int T = s.T, B = s.B, I = s.I, H = s.H, G = 3 * H;
  GruResult r;
  r.out.assign(size_t(T) * B * H, 0.0);
  r.gates.assign(size_t(T) * B * G, 0.0);
  r.ha_n.assign(size_t(T) * B * H, 0.0);
  std::vector<double> h = h0.empty() ? std::vector<double>(size_t(B) * H, 0.0) : h0;
  for (int step = 0; step < T; ++step) {
    const int t = reverse ? T - 1 - step : step;
    std::vector<double> h_new(size_t(B) * H);
    for (int b = 0; b < B; ++b) {
      std::vector<double> xa(G), ha(G);
      for (int g = 0; g < G; ++g) {
        double sx = p.b_ih[g], sh = p.b_hh[g];
        for (int i = 0; i < I; ++i)
          sx += p.w_ih[g * I + i] * x[(t * B + b) * I + i] * mask_at(masks.x, b * I + i);
        for (int k = 0; k < H; ++k)
          sh += p.w_hh[g * H + k] * h[b * H + k] * mask_at(masks.h, b * H + k);
        xa[g] = sx;
        ha[g] = sh;
      }
      for (int j = 0; j < H; ++j) {
        const double rg = sigmoid(xa[j] + ha[j]);
        const double zg = sigmoid(xa[H + j] + ha[H + j]);
        const double ng = std::tanh(xa[2 * H + j] + rg * ha[2 * H + j]);
        h_new[b * H + j] = (1.0 - zg) * ng + zg * h[b * H + j];
        double* gates = &r.gates[(t * B + b) * G];
        gates[j] = rg;
        gates[H + j] = zg;
        gates[2 * H + j] = ng;
        r.ha_n[(t * B + b) * H + j] = ha[2 * H + j];
      }
    }
    h = h_new;
    for (int i = 0; i < B * H; ++i) r.out[t * B * H + i] = h[i];
  }
  r.h_n = h;
  return r;
}

inline RnnGrads gru_backward(const RnnShape& s, const RnnParams& p, const std::vector<double>& x,
                             const std::vector<double>& h0, const RnnMasks& masks, bool reverse,
                             const GruResult& fwd, const std::vector<double>& dout,
                             const std::vector<double>& dh_n) {
  const int T = s.T, B = s.B, I = s.I, H = s.H, G = 3 * H;
  RnnGrads d;
  d.dx.assign(size_t(T) * B * I, 0.0);
  d.dw_ih.assign(size_t(G) * I, 0.0);
  d.dw_hh.assign(size_t(G) * H, 0.0);
  d.db_ih.assign(G, 0.0);
  d.db_hh.assign(G, 0.0);
  std::vector<double> dh_next = dh_n.empty() ? std::vector<double>(size_t(B) * H, 0.0) : dh_n;
  const std::vector<double> zeros(size_t(B) * H, 0.0);
  for (int step = T - 1; step >= 0; --step) {
    const int t = reverse ? T - 1 - step : step;
    const int t_prev = reverse ? t + 1 : t - 1;
    const double* h_prev = step == 0 ? (h0.empty() ? zeros.data() : h0.data()) : &fwd.out[t_prev * B * H];
    std::vector<double> dh_prev(size_t(B) * H, 0.0);
    for (int b = 0; b < B; ++b) {
      const double* gates = &fwd.gates[(t * B + b) * G];
      std::vector<double> dxa(G), dha(G);
      for (int j = 0; j < H; ++j) {
        const double rg = gates[j], zg = gates[H + j], ng = gates[2 * H + j];
        const double dh = (dout.empty() ? 0.0 : dout[(t * B + b) * H + j]) + dh_next[b * H + j];
        const double dn = dh * (1.0 - zg), dz = dh * (h_prev[b * H + j] - ng);
        dh_prev[b * H + j] += dh * zg;
        const double dan = dn * (1.0 - ng * ng);
        const double dar = dan * fwd.ha_n[(t * B + b) * H + j] * rg * (1.0 - rg);
        const double daz = dz * zg * (1.0 - zg);
        dxa[j] = dar;
        dxa[H + j] = daz;
        dxa[2 * H + j] = dan;
        dha[j] = dar;
        dha[H + j] = daz;
        dha[2 * H + j] = dan * rg;
      }
      rnn_backward_products(s, p, x, masks, t, b, dxa, dha, h_prev, d, dh_prev);
    }
    dh_next = dh_prev;
  }
  d.dh0 = dh_next;
  return d;
}

}  // namespace gesturecl::reference
