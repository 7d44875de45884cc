#include "nn/layers/batchnorm.hpp"

namespace gesturecl::nn {

namespace {
std::string option(int per_item) { return "-DBN_PER_ITEM=" + std::to_string(per_item); }
}  // namespace

BatchNorm::BatchNorm(Context& ctx, const std::string& prefix, int features, float momentum,
                     float epsilon)
    : weight(ctx, prefix + ".weight", {features}),
      bias(ctx, prefix + ".bias", {features}),
      running_mean(ctx, std::vector<float>(features, 0.0f)),
      running_var(ctx, std::vector<float>(features, 1.0f)),
      running_mean_name(prefix + ".running_mean"),
      running_var_name(prefix + ".running_var"),
      per_item_(ctx.batchnorm_features_per_item()),
      forward_train_(ctx, {"batchnorm.cl"}, "batchnorm_forward_train", option(per_item_)),
      forward_infer_(ctx, {"batchnorm.cl"}, "batchnorm_forward_infer", option(per_item_)),
      backward_(ctx, {"batchnorm.cl"}, "batchnorm_backward", option(per_item_)),
      sums_(ctx, {"batchnorm.cl"}, "batchnorm_sums", option(per_item_)),
      forward_apply_(ctx, {"batchnorm.cl"}, "batchnorm_forward_apply", option(per_item_)),
      backward_sums_(ctx, {"batchnorm.cl"}, "batchnorm_backward_sums", option(per_item_)),
      backward_apply_(ctx, {"batchnorm.cl"}, "batchnorm_backward_apply", option(per_item_)),
      F_(features),
      momentum_(momentum),
      epsilon_(epsilon),
      mean_(ctx, features),
      inv_std_(ctx, features),
      sum_x_(ctx, features),
      sum_sq_(ctx, features),
      grad_sums_(ctx, 2 * size_t(features)) {
  weight.value.fill(1.0f);
}

void BatchNorm::forward(const Buffer<float>& x, int R, Buffer<float>& y, bool train) {
  R_ = R;
  train_ = train;
  x_ = &x;
  const Range items = grid(), local = group();
  synced_ = train && distributed(replicas_);
  if (synced_) {
    // Equal shares: the global batch has count() * R rows.
    const int Rg = R * replicas_->count();
    sums_.args(sum_x_, x, nullptr, Rg, R, F_).launch(items, local);
    replicas_->sum(sum_x_, size_t(F_));
    sums_.args(sum_sq_, x, sum_x_, Rg, R, F_).launch(items, local);
    replicas_->sum(sum_sq_, size_t(F_));
    forward_apply_.args(y, x, weight.value, bias.value, mean_, inv_std_, running_mean, running_var, sum_x_, sum_sq_,
                        Rg, R, F_, momentum_, epsilon_)
        .launch(items, local);
  } else if (train) {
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
  Buffer<float>* dgamma = weight.frozen ? nullptr : &weight.grad;
  Buffer<float>* dbeta = bias.frozen ? nullptr : &bias.grad;
  if (synced_) {
    const Range items = grid(), local = group();
    backward_sums_.args(grad_sums_, dy, *x_, mean_, inv_std_, dgamma, dbeta, R_, F_).launch(items, local);
    if (dx == nullptr) return;
    replicas_->sum(grad_sums_, 2 * size_t(F_));
    backward_apply_.args(*dx, dy, *x_, weight.value, mean_, inv_std_, grad_sums_, R_ * replicas_->count(), R_, F_)
        .launch(items, local);
    return;
  }
  backward_.args(dx, dy, *x_, weight.value, mean_, inv_std_, dgamma, dbeta, R_, F_,
                 train_ ? 1 : 0)
      .launch(grid(), group());
}

}  // namespace gesturecl::nn
