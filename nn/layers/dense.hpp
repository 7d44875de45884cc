// Dense (fully connected) layer over rows: y (N, O) = f(x (N, I) W^T + b), with W (O, I) and
// b (O) in PyTorch's nn.Linear layout ("<prefix>.weight", "<prefix>.bias"); N = B*T for a
// sequence (a per-frame layer) or B. f is linear, relu, sigmoid or tanh (kernels/dense.cl).
// forward() keeps references to x and y for backward(): both must stay alive until then.
#pragma once

#include "nn/ops/gemm.hpp"
#include "nn/layers/param.hpp"
#include "nn/ops/tensor_ops.hpp"

namespace gesturecl::nn {

enum class Activation { Linear = 0, Relu = 1, Sigmoid = 2, Tanh = 3 };

class Dense {
 public:
  Dense(Context& ctx, const std::string& prefix, int in_features, int out_features,
        Activation activation = Activation::Linear);
  int in_features() const { return I_; }
  int out_features() const { return O_; }
  std::vector<Param*> params() { return {&weight, &bias}; }

  // x (N, I) -> y (N, O).
  void forward(const Buffer<float>& x, int N, Buffer<float>& y);
  // dy (N, O) -> weight.grad, bias.grad +=; dx (N, I) written (or added), when not null.
  void backward(const Buffer<float>& dy, Buffer<float>* dx, bool accumulate_dx = false);

  // The product's path for NT (Gemm::nt_path): Auto picks by the rows, so a row's bits depend
  // on how many rows run with it; one fixed path makes each row's result the same at any N
  // (the generator's inference, so that generate --stream equals generate).
  void set_nt_path(Gemm::NtPath path) { gemm_.nt_path = path; }

  Param weight, bias;

 private:
  Context& ctx_;
  Gemm gemm_;
  TensorOps ops_;
  Kernel act_forward_, act_backward_;
  int I_, O_;
  Activation activation_;
  int N_ = 0;
  const Buffer<float>* x_ = nullptr;
  const Buffer<float>* y_ = nullptr;
  Buffer<float> d_pre_;  // gradient before the activation (N, O)
};

}  // namespace gesturecl::nn
