// Moving recurrent parameters, masks and gradients between a device layer and the references
// (conformance/reference/), for the test suites and `gesturecl conformance` alike.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "conformance/compare.hpp"
#include "conformance/random.hpp"
#include "conformance/reference/rnn_common.hpp"
#include "nn/layers/recurrent.hpp"

namespace gesturecl {

// Parameters drawn like PyTorch's default init, U(-1/sqrt(H), 1/sqrt(H)), rounded to float.
inline reference::RnnParams random_rnn_params(const reference::RnnShape& s, int gates,
                                              std::uint32_t seed) {
  const double k = 1.0 / std::sqrt(static_cast<double>(s.H));
  return {random_values(size_t(gates) * s.H * s.I, seed, -k, k),
          random_values(size_t(gates) * s.H * s.H, seed + 1, -k, k),
          random_values(size_t(gates) * s.H, seed + 2, -k, k),
          random_values(size_t(gates) * s.H, seed + 3, -k, k)};
}

inline void upload_params(nn::Recurrent& layer, const reference::RnnParams& p) {
  layer.weight_ih.value.upload(to_float(p.w_ih));
  layer.weight_hh.value.upload(to_float(p.w_hh));
  layer.bias_ih.value.upload(to_float(p.b_ih));
  layer.bias_hh.value.upload(to_float(p.b_hh));
}

// The masks the device drew in its last forward, for the reference.
inline reference::RnnMasks device_masks(const nn::Recurrent& layer, int B) {
  reference::RnnMasks m;
  if (const auto* mx = layer.input_mask()) {
    m.x = to_double(mx->download());
    m.x.resize(size_t(B) * layer.input_size());
  }
  if (const auto* mh = layer.recurrent_mask()) {
    m.h = to_double(mh->download());
    m.h.resize(size_t(B) * layer.hidden_size());
  }
  return m;
}

// Weight gradients sum T*B terms: the absolute part grows with the number of terms.
inline Tolerance grad_tolerance(const reference::RnnShape& s) {
  return {2e-5 * std::sqrt(static_cast<double>(s.T) * s.B), 2e-4};
}

}  // namespace gesturecl
