// Minibatch discrimination (Salimans et al. 2016; paper eq. 2) over a batch of N samples of A
// features (kernels/minibatch.cl + gemm.cl):
//   M = x W, W (A, K*C) viewed as K kernels of C dimensions;
//   o[i,k] = sum_{j != i} exp(-||M[i,k,:] - M[j,k,:]||_1);
//   out (N, A + K) = concat(x, o).
// The parameter is "<prefix>.weight" of shape (A, K, C).
#pragma once

#include "nn/gemm.hpp"
#include "nn/param.hpp"
#include "nn/tensor_ops.hpp"

namespace gesturecl::nn {

class MinibatchDiscrimination {
 public:
  MinibatchDiscrimination(Context& ctx, const std::string& prefix, int in_features, int kernels,
                          int dims);
  int in_features() const { return A_; }
  int out_features() const { return A_ + K_; }
  std::vector<Param*> params() { return {&weight}; }

  // x (N, A) -> out (N, A + K). Keeps a reference to x for backward.
  void forward(const Buffer<float>& x, int N, Buffer<float>& out);
  // dout (N, A + K) -> weight.grad += ..., dx (N, A) written (or added to).
  void backward(const Buffer<float>& dout, Buffer<float>* dx, bool accumulate_dx = false);

  Param weight;

 private:
  Context& ctx_;
  Gemm gemm_;
  TensorOps ops_;
  Kernel forward_, backward_;
  int A_, K_, C_;
  int N_ = 0;
  const Buffer<float>* x_ = nullptr;
  Buffer<float> m_, dm_;          // (N, K*C)
  Buffer<float> dm_t_, dx_t_, dx_tmp_;  // dm^T (K*C, N), dx^T (A, N), dx (N, A) when accumulating
};

}  // namespace gesturecl::nn
