#include "nn/optim/optim.hpp"

#include <cmath>
#include <limits>

namespace gesturecl::nn {

namespace {
std::vector<Buffer<float>> zeros_like(Context& ctx, const std::vector<Param*>& params) {
  std::vector<Buffer<float>> state;
  for (const Param* p : params) state.emplace_back(ctx, std::vector<float>(p->count(), 0.0f));
  return state;
}
int as_int(std::size_t n) { return static_cast<int>(n); }
constexpr int kAllFinite = std::numeric_limits<int>::max();

// Reads and clears an optimizer's nonfinite flag (optim.cl); the parameter's name or "".
std::string take_nonfinite(Buffer<int>& flag, const std::vector<Param*>& params) {
  const int k = flag.download()[0];
  if (k == kAllFinite) return "";
  flag.fill(kAllFinite);
  return k >= 0 && std::size_t(k) < params.size() ? params[std::size_t(k)]->name : "parameter " + std::to_string(k);
}
}  // namespace

GradTools::GradTools(Context& ctx)
    : ctx_(ctx),
      reduce_(ctx),
      ops_(ctx),
      clip_scale_(ctx, {"optim.cl"}, "clip_scale"),
      scale_by_(ctx, {"optim.cl"}, "scale_by"),
      sums_(ctx, 1),
      scale_(ctx, 1),
      norm_sq_(ctx, 1) {}

void GradTools::zero(const std::vector<Param*>& params) {
  for (Param* p : params) ops_.fill(p->grad, as_int(p->count()), 0.0f);
}

void GradTools::clip_global_norm(const std::vector<Param*>& params, float max_norm) {
  const int count = as_int(params.size());
  ensure_size(ctx_, sums_, params.size());
  for (int k = 0; k < count; ++k) {
    reduce_.sum(sums_, k, params[k]->grad, as_int(params[k]->count()), 1.0f, nullptr, false, true);
  }
  clip_scale_.args(scale_, sums_, count, max_norm).launch(1, 1);
  reduce_.sum(norm_sq_, 0, sums_, count);
  for (Param* p : params) scale_by_.args(p->grad, as_int(p->count()), scale_).launch(p->count(), 64);
}

RmsProp::RmsProp(Context& ctx, std::vector<Param*> params, float lr_, float rho, float eps)
    : Optimizer(lr_), params_(std::move(params)), rho_(rho), eps_(eps),
      step_(ctx, {"optim.cl"}, "rmsprop_step"), v_(zeros_like(ctx, params_)),
      nonfinite_(ctx, std::vector<int>{kAllFinite}) {}

void RmsProp::step() {
  for (std::size_t k = 0; k < params_.size(); ++k) {
    Param& p = *params_[k];
    step_.args(p.value, p.grad, v_[k], as_int(p.count()), lr, rho_, eps_, nonfinite_, as_int(k))
        .launch(p.count(), 64);
    p.value.mark_written();
  }
}

std::string RmsProp::nonfinite_gradient() { return take_nonfinite(nonfinite_, params_); }

std::string Adam::nonfinite_gradient() { return take_nonfinite(nonfinite_, params_); }

std::vector<StateTensor> RmsProp::state(const std::string& prefix) {
  std::vector<StateTensor> out;
  for (std::size_t k = 0; k < params_.size(); ++k)
    out.push_back({prefix + "." + params_[k]->name + ".v", params_[k]->shape, &v_[k]});
  return out;
}

std::vector<StateTensor> Adam::state(const std::string& prefix) {
  std::vector<StateTensor> out;
  for (std::size_t k = 0; k < params_.size(); ++k) {
    out.push_back({prefix + "." + params_[k]->name + ".m", params_[k]->shape, &m_[k]});
    out.push_back({prefix + "." + params_[k]->name + ".v", params_[k]->shape, &v_[k]});
  }
  return out;
}

Adam::Adam(Context& ctx, std::vector<Param*> params, float lr_, float beta1, float beta2, float eps)
    : Optimizer(lr_), params_(std::move(params)), b1_(beta1), b2_(beta2), eps_(eps),
      step_(ctx, {"optim.cl"}, "adam_step"), m_(zeros_like(ctx, params_)), v_(zeros_like(ctx, params_)),
      nonfinite_(ctx, std::vector<int>{kAllFinite}) {}

void Adam::step() {
  ++t_;
  const float bc1 = static_cast<float>(1.0 - std::pow(double(b1_), t_));
  const float bc2 = static_cast<float>(1.0 - std::pow(double(b2_), t_));
  for (std::size_t k = 0; k < params_.size(); ++k) {
    Param& p = *params_[k];
    step_.args(p.value, p.grad, m_[k], v_[k], as_int(p.count()), lr, b1_, b2_, eps_, bc1, bc2, nonfinite_, as_int(k))
        .launch(p.count(), 64);
    p.value.mark_written();
  }
}

}  // namespace gesturecl::nn
