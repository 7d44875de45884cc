// Batch normalisation per feature over all rows of x (R, F), R = B*T for a sequence
// (kernels/batchnorm.cl). Keras defaults: momentum 0.99 (running = 0.99 running + 0.01 batch;
// PyTorch's momentum 0.01 means the same), epsilon 1e-3; the running variance is updated with
// the biased batch variance (Keras), PyTorch uses the unbiased one. Training mode normalises
// with the batch statistics and updates the running ones; inference mode uses the running ones.
// Parameters "<prefix>.weight" (gamma, init 1) and "<prefix>.bias" (beta, init 0); buffers
// "<prefix>.running_mean" (init 0) and "<prefix>.running_var" (init 1).
// With replicas (data-parallel training, nn/replicas.hpp) the training statistics, and the sums
// of the backward pass, are over the global batch: every replica normalises with the same mean
// and variance and updates the same running statistics, as one process with the whole batch.
#pragma once

#include "backend/kernel.hpp"
#include "nn/layers/param.hpp"
#include "nn/replicas.hpp"

namespace gesturecl::nn {

class BatchNorm {
 public:
  BatchNorm(Context& ctx, const std::string& prefix, int features, float momentum = 0.99f,
            float epsilon = 1e-3f);
  int features() const { return F_; }
  std::vector<Param*> params() { return {&weight, &bias}; }
  // The running statistics, under their names (for checkpoints).
  std::vector<StateTensor> state() {
    return {{running_mean_name, {F_}, &running_mean}, {running_var_name, {F_}, &running_var}};
  }

  // x (R, F) -> y (R, F). Keeps a reference to x for backward.
  void forward(const Buffer<float>& x, int R, Buffer<float>& y, bool train);
  // dy (R, F) -> gamma/beta grads +=; dx written when not null (with the mode of the forward).
  void backward(const Buffer<float>& dy, Buffer<float>* dx);
  // Training statistics over every replica's rows (null: this process's rows alone).
  void set_replicas(Replicas* r) { replicas_ = r; }

  Param weight, bias;
  Buffer<float> running_mean, running_var;
  std::string running_mean_name, running_var_name;

 private:
  // Features per work-item (Context::batchnorm_features_per_item: 16 in the CPU family, 1 in
  // the SIMT one), the grid over the features and its work-group: one work-item per group in
  // the CPU family (each is a float16 loop), up to 64 lanes in the SIMT one.
  int per_item_;
  Range grid() const { return Range((static_cast<std::size_t>(F_) + per_item_ - 1) / per_item_); }
  Range group() const { return Range(per_item_ == 1 ? 64 : 1); }
  Kernel forward_train_, forward_infer_, backward_;
  Kernel sums_, forward_apply_, backward_sums_, backward_apply_;  // with replicas
  int F_;
  float momentum_, epsilon_;
  int R_ = 0;
  bool train_ = false;
  const Buffer<float>* x_ = nullptr;
  Buffer<float> mean_, inv_std_;  // the statistics the last forward used (F)
  Replicas* replicas_ = nullptr;
  bool synced_ = false;            // the last forward used the global statistics
  Buffer<float> sum_x_, sum_sq_, grad_sums_;  // F, F, 2F: the global sums
};

}  // namespace gesturecl::nn
