#include "nn/layers/softmax.hpp"

namespace gesturecl::nn {

Softmax::Softmax(Context& ctx)
    : forward_(ctx, {"softmax.cl"}, "softmax_forward"),
      backward_(ctx, {"softmax.cl"}, "softmax_backward") {}

void Softmax::forward(const Buffer<float>& x, int rows, int C, Buffer<float>& y) {
  rows_ = rows;
  C_ = C;
  y_ = &y;
  forward_.args(y, x, rows, C).launch(rows, 64);
}

void Softmax::backward(const Buffer<float>& dy, Buffer<float>& dx) {
  if (y_ == nullptr) throw BackendError("Softmax::backward before forward");
  backward_.args(dx, dy, *y_, rows_, C_).launch(rows_, 64);
}

}  // namespace gesturecl::nn
