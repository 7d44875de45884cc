// Optimizers over a list of parameters (kernels/optim.cl): RMSprop with Keras semantics (the
// paper's adversarial stage) and Adam; gradient zeroing; global-norm gradient clipping, whose
// norm is a deterministic two-pass sum computed and applied on the device.
#pragma once

#include <string>
#include <vector>

#include "backend/kernel.hpp"
#include "nn/layers/param.hpp"
#include "nn/ops/reduce.hpp"
#include "nn/ops/tensor_ops.hpp"

namespace gesturecl::nn {

// Sets every parameter's gradient to 0 (one kernel per parameter).
class GradTools {
 public:
  explicit GradTools(Context& ctx);
  void zero(const std::vector<Param*>& params);
  // Scales all gradients by max_norm / norm when their global L2 norm exceeds max_norm. The
  // squared norm lands in norm_squared[0] (for logging) and never leaves the device otherwise.
  void clip_global_norm(const std::vector<Param*>& params, float max_norm);
  const Buffer<float>& norm_squared() const { return norm_sq_; }

 private:
  Context& ctx_;
  Reduce reduce_;
  TensorOps ops_;
  Kernel clip_scale_, scale_by_;
  Buffer<float> sums_, scale_, norm_sq_;
};

// What the training stages need of an optimizer: a step over its parameters' gradients, its
// learning rate, and its state as named tensors (what a checkpoint keeps so that a resumed run
// continues bit for bit), with a step counter where the update depends on it.
class Optimizer {
 public:
  explicit Optimizer(float lr_) : lr(lr_) {}
  virtual ~Optimizer() = default;
  virtual void step() = 0;
  // The name of the first parameter (in the optimizer's order) whose gradient was not finite
  // (NaN or infinite) in a step since the last call, or "" when every one was; reads one int
  // from the device and clears it. Optimizers that do not watch return "".
  virtual std::string nonfinite_gradient() { return ""; }
  virtual std::vector<StateTensor> state(const std::string& prefix) = 0;
  virtual int steps() const { return 0; }
  virtual void set_steps(int) {}
  float lr;
};

// v = rho v + (1 - rho) g^2;  p -= lr g / (sqrt(v) + eps). Keras defaults.
class RmsProp : public Optimizer {
 public:
  RmsProp(Context& ctx, std::vector<Param*> params, float lr = 1e-3f, float rho = 0.9f,
          float eps = 1e-7f);
  void step() override;
  std::string nonfinite_gradient() override;
  // The mean squares v, one tensor per parameter, named "<prefix>.<param>.v".
  std::vector<StateTensor> state(const std::string& prefix) override;

 private:
  std::vector<Param*> params_;
  float rho_, eps_;
  Kernel step_;
  std::vector<Buffer<float>> v_;
  Buffer<int> nonfinite_;  // the least parameter index with a non-finite gradient, or INT_MAX
};

// m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2; p -= lr m_hat / (sqrt(v_hat) + eps), with the
// bias corrections of step t = 1, 2, ... (Kingma & Ba; PyTorch's form). eps defaults to Keras'.
class Adam : public Optimizer {
 public:
  Adam(Context& ctx, std::vector<Param*> params, float lr = 1e-3f, float beta1 = 0.9f,
       float beta2 = 0.999f, float eps = 1e-7f);
  void step() override;
  int steps() const override { return t_; }
  void set_steps(int t) override { t_ = t; }  // on resume, with state()
  std::string nonfinite_gradient() override;
  // The moments m and v, "<prefix>.<param>.m" / ".v".
  std::vector<StateTensor> state(const std::string& prefix) override;

 private:
  std::vector<Param*> params_;
  float b1_, b2_, eps_;
  int t_ = 0;
  Kernel step_;
  std::vector<Buffer<float>> m_, v_;
  Buffer<int> nonfinite_;
};

}  // namespace gesturecl::nn
