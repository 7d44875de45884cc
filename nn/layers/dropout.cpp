#include "nn/layers/dropout.hpp"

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
      .launch((static_cast<std::size_t>(n) + 63) / 64, 16);  // 64 values a work-item
}

void Dropout::apply_seq(Buffer<float>& y, const Buffer<float>& x, const Buffer<float>& mask,
                        int T, int BF, bool accumulate) {
  apply_seq_.args(y, x, mask, T, BF, accumulate ? 1 : 0).launch(Range(BF, T), Range(64, 1));
}

DropoutLayer::DropoutLayer(Context& ctx)
    : ctx_(ctx), drop_(ctx), mask_(ctx, 1), out_(ctx, 1), dx_(ctx, 1) {}

const Buffer<float>& DropoutLayer::forward(const Buffer<float>& x, int n, bool train, RngKey key) {
  n_ = n;
  active_ = train && p > 0.0f;
  if (!active_) return x;
  if (mask_.size() < size_t(n)) mask_ = Buffer<float>(ctx_, n);
  if (out_.size() < size_t(n)) out_ = Buffer<float>(ctx_, n);
  drop_.mask(mask_, n, p, key);
  drop_.apply_seq(out_, x, mask_, 1, n);
  return out_;
}

const Buffer<float>& DropoutLayer::backward(const Buffer<float>& dy) {
  if (!active_) return dy;
  if (dx_.size() < size_t(n_)) dx_ = Buffer<float>(ctx_, n_);
  drop_.apply_seq(dx_, dy, mask_, 1, n_);
  return dx_;
}

}  // namespace gesturecl::nn
