#include "nn/batchnorm.hpp"

namespace gesturecl::nn {

BatchNorm::BatchNorm(Context& ctx, const std::string& prefix, int features, float momentum,
                     float epsilon)
    : weight(ctx, prefix + ".weight", {features}),
      bias(ctx, prefix + ".bias", {features}),
      running_mean(ctx, std::vector<float>(features, 0.0f)),
      running_var(ctx, std::vector<float>(features, 1.0f)),
      running_mean_name(prefix + ".running_mean"),
      running_var_name(prefix + ".running_var"),
      forward_train_(ctx, {"batchnorm.cl"}, "batchnorm_forward_train"),
      forward_infer_(ctx, {"batchnorm.cl"}, "batchnorm_forward_infer"),
      backward_(ctx, {"batchnorm.cl"}, "batchnorm_backward"),
      F_(features),
      momentum_(momentum),
      epsilon_(epsilon),
      mean_(ctx, features),
      inv_std_(ctx, features) {
  weight.value.fill(1.0f);
}

void BatchNorm::forward(const Buffer<float>& x, int R, Buffer<float>& y, bool train) {
  R_ = R;
  train_ = train;
  x_ = &x;
  // Sixteen features a work-item (kernels/batchnorm.cl), in work-groups of one.
  const Range items((static_cast<std::size_t>(F_) + 15) / 16), local(1);
  if (train) {
    forward_train_.args(y, x, weight.value, bias.value, mean_, inv_std_, running_mean, running_var,
                        R, F_, momentum_, epsilon_)
        .launch(items, local);
  } else {
    forward_infer_.args(y, x, weight.value, bias.value, mean_, inv_std_, running_mean, running_var,
                        R, F_, epsilon_)
        .launch(items, local);
  }
}

void BatchNorm::backward(const Buffer<float>& dy, Buffer<float>* dx) {
  if (x_ == nullptr) throw BackendError("BatchNorm::backward before forward");
  backward_.args(dx, dy, *x_, weight.value, mean_, inv_std_, weight.grad, bias.grad, R_, F_,
                 train_ ? 1 : 0)
      .launch(Range((static_cast<std::size_t>(F_) + 15) / 16), Range(1));
}

}  // namespace gesturecl::nn
