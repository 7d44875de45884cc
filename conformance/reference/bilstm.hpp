// Reference bidirectional LSTM: a forward and a reverse LSTM (conformance/reference/lstm.hpp) over the
// same input, outputs concatenated per step into (T, B, 2H): forward in [0, H), reverse in
// [H, 2H). Zero initial states, as the networks use it.
#pragma once

#include <vector>

#include "conformance/reference/lstm.hpp"

namespace gesturecl::reference {

struct BiLstmResult {
  LstmResult fwd, rev;
  std::vector<double> out;  // (T, B, 2H)
};

inline BiLstmResult bilstm_forward(const RnnShape& s, const RnnParams& pf, const RnnParams& pr,
                                   const std::vector<double>& x, const RnnMasks& mf,
                                   const RnnMasks& mr) {
  BiLstmResult r;
  r.fwd = lstm_forward(s, pf, x, {}, {}, mf, false);
  r.rev = lstm_forward(s, pr, x, {}, {}, mr, true);
  const int H = s.H, rows = s.T * s.B;
  r.out.assign(size_t(rows) * 2 * H, 0.0);
  for (int row = 0; row < rows; ++row) {
    for (int j = 0; j < H; ++j) {
      r.out[row * 2 * H + j] = r.fwd.out[row * H + j];
      r.out[row * 2 * H + H + j] = r.rev.out[row * H + j];
    }
  }
  return r;
}

struct BiLstmGrads {
  RnnGrads fwd, rev;
  std::vector<double> dx;
};

// dout (T, B, 2H) (empty: none); dh_n_fwd / dh_n_rev (B, H) (empty: none).
inline BiLstmGrads bilstm_backward(const RnnShape& s, const RnnParams& pf, const RnnParams& pr,
                                   const std::vector<double>& x, const RnnMasks& mf,
                                   const RnnMasks& mr, const BiLstmResult& fwd,
                                   const std::vector<double>& dout,
                                   const std::vector<double>& dh_n_fwd,
                                   const std::vector<double>& dh_n_rev) {
  const int H = s.H, rows = s.T * s.B;
  std::vector<double> df, dr;
  if (!dout.empty()) {
    df.assign(size_t(rows) * H, 0.0);
    dr.assign(size_t(rows) * H, 0.0);
    for (int row = 0; row < rows; ++row) {
      for (int j = 0; j < H; ++j) {
        df[row * H + j] = dout[row * 2 * H + j];
        dr[row * H + j] = dout[row * 2 * H + H + j];
      }
    }
  }
  BiLstmGrads g;
  g.fwd = lstm_backward(s, pf, x, {}, {}, mf, false, fwd.fwd, df, dh_n_fwd, {});
  g.rev = lstm_backward(s, pr, x, {}, {}, mr, true, fwd.rev, dr, dh_n_rev, {});
  g.dx = g.fwd.dx;
  for (size_t i = 0; i < g.dx.size(); ++i) g.dx[i] += g.rev.dx[i];
  return g;
}

}  // namespace gesturecl::reference
