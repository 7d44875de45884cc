#include "nn/dropout.hpp"

#include <string>

namespace gesturecl::nn {

Dropout::Dropout(Context& ctx)
    : mask_(ctx, {"philox.cl", "dropout.cl"}, "dropout_mask"),
      apply_seq_(ctx, {"philox.cl", "dropout.cl"}, "dropout_apply_seq") {}

void Dropout::mask(Buffer<float>& mask, int n, float p, RngKey key) {
  if (!(p >= 0.0f && p < 1.0f)) {
    throw BackendError("dropout probability must be in [0, 1), got " + std::to_string(p));
  }
  mask_.args(mask, n, p, static_cast<cl_uint>(key.seed & 0xffffffffu),
             static_cast<cl_uint>(key.seed >> 32), key.step, key.tensor)
      .launch(n, 64);
}

void Dropout::apply_seq(Buffer<float>& y, const Buffer<float>& x, const Buffer<float>& mask,
                        int T, int BF, bool accumulate) {
  apply_seq_.args(y, x, mask, T, BF, accumulate ? 1 : 0).launch(T * BF, 64);
}

}  // namespace gesturecl::nn
