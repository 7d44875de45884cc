// Softmax over the C classes of every row (kernels/softmax.cl): the phase classifier's class
// probabilities, which feed the phase discriminator, with the backward that carries the
// generator's gradient through them. (Training the classifier uses the fused softmax
// cross-entropy of nn/layers/loss.hpp on the logits instead.)
#pragma once

#include "backend/kernel.hpp"

namespace gesturecl::nn {

class Softmax {
 public:
  explicit Softmax(Context& ctx);
  // x (rows, C) -> y (rows, C). Keeps a reference to y for backward.
  void forward(const Buffer<float>& x, int rows, int C, Buffer<float>& y);
  // dy (rows, C) -> dx (rows, C), written.
  void backward(const Buffer<float>& dy, Buffer<float>& dx);

 private:
  Kernel forward_, backward_;
  int rows_ = 0, C_ = 0;
  const Buffer<float>* y_ = nullptr;
};

}  // namespace gesturecl::nn
