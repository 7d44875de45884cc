#include "nn/layers/loss.hpp"

#include "nn/layers/param.hpp"

namespace gesturecl::nn {

Loss::Loss(Context& ctx)
    : ctx_(ctx),
      reduce_(ctx),
      bce_(ctx, {"loss.cl"}, "bce_logits"),
      mse_(ctx, {"loss.cl"}, "mse"),
      xent_weights_(ctx, {"loss.cl"}, "xent_row_weights"),
      xent_(ctx, {"loss.cl"}, "softmax_xent"),
      continuity_(ctx, {"loss.cl"}, "continuity"),
      finger_terms_(ctx, {"loss.cl"}, "finger_terms"),
      finger_grad_(ctx, {"loss.cl"}, "finger_grad"),
      terms_(ctx, 1),
      denom_(ctx, 1) {}

void Loss::bce_logits(Buffer<float>& value, int slot, Buffer<float>& grad,
                      const Buffer<float>& logits, int n, float target,
                      const Buffer<float>* targets, LossOptions o) {
  ensure_size(ctx_, terms_, size_t(n));
  bce_.args(terms_, grad, logits, targets, target, n, o.weight, o.accumulate ? 1 : 0).launch(n, 64);
  reduce_.sum(value, slot, terms_, n, 1.0f / static_cast<float>(n));
}

void Loss::mse(Buffer<float>& value, int slot, Buffer<float>& grad, const Buffer<float>& pred,
               const Buffer<float>& target, int n, LossOptions o) {
  ensure_size(ctx_, terms_, size_t(n));
  mse_.args(terms_, grad, pred, target, n, o.weight, o.accumulate ? 1 : 0).launch(n, 64);
  reduce_.sum(value, slot, terms_, n, 1.0f / static_cast<float>(n));
}

void Loss::softmax_xent(Buffer<float>& value, int slot, Buffer<float>& grad,
                        const Buffer<float>& logits, const Buffer<int>& labels, int rows, int C,
                        const Buffer<float>* class_weights, LossOptions o) {
  ensure_size(ctx_, terms_, size_t(rows));
  xent_weights_.args(terms_, labels, class_weights, rows).launch(rows, 64);
  reduce_.sum(denom_, 0, terms_, rows);
  if (distributed(replicas_)) replicas_->sum(denom_, 1, 1.0f / static_cast<float>(replicas_->count()));
  xent_.args(terms_, grad, logits, labels, class_weights, denom_, rows, C, o.weight,
             o.accumulate ? 1 : 0)
      .launch(rows, 64);
  reduce_.sum(value, slot, terms_, rows, 1.0f, &denom_);
}

void Loss::continuity(Buffer<float>& value, int slot, Buffer<float>& grad, const Buffer<float>& x,
                      int T, int B, int F, LossOptions o) {
  ensure_size(ctx_, terms_, size_t(B) * F);
  continuity_.args(terms_, grad, x, T, B, F, o.weight, o.accumulate ? 1 : 0).launch(Range(F, B, T), Range(std::min(F, 64), 1, 1));
  // B == 1: no pair, the terms are all 0 and the scale is irrelevant.
  reduce_.sum(value, slot, terms_, B * F, B > 1 ? 1.0f / static_cast<float>((B - 1) * F) : 0.0f);
}

void Loss::finger(Buffer<float>& value, int slot, Buffer<float>& grad, const Buffer<float>& x,
                  const Buffer<float>& y, int R, int J3, const Buffer<int>& pairs, int P,
                  LossOptions o) {
  const int n = R * P * 3;
  ensure_size(ctx_, terms_, size_t(n));
  finger_terms_.args(terms_, x, y, pairs, P, R, J3).launch(Range(3, P, R), Range(3, 1, 1));
  finger_grad_.args(grad, x, y, pairs, P, R, J3, o.weight, o.accumulate ? 1 : 0)
      .launch(Range(3, J3 / 3, R), Range(3, 1, 1));
  reduce_.sum(value, slot, terms_, n, 1.0f / static_cast<float>(n));
}

}  // namespace gesturecl::nn
