// The training losses (kernels/loss.cl + reduce.cl). Each call writes the loss value (an
// unweighted mean) into value[slot] on the device and the gradient w.r.t. its input into grad,
// scaled by `weight` and written, or added when accumulate is true, so that one gradient buffer
// can collect several objectives (the generator's adversarial, MSE, continuity and finger
// terms). Sums are deterministic (nn/ops/reduce.hpp); nothing is read back to the host.
#pragma once

#include <vector>

#include "nn/ops/reduce.hpp"
#include "nn/replicas.hpp"

namespace gesturecl::nn {

struct LossOptions {
  float weight = 1.0f;      // scales the gradient (not the reported value)
  bool accumulate = false;  // grad += instead of grad =
};

class Loss {
 public:
  explicit Loss(Context& ctx);
  // Data-parallel training: softmax_xent's normaliser (the annotated frames' weight) is the
  // global batch's, divided by count() (nn/replicas.hpp's convention: each replica's gradient
  // is count() times its share of the global mean's, and the steps average them). The other
  // losses are means over equal shares and need nothing.
  void set_replicas(Replicas* r) { replicas_ = r; }

  // Binary cross-entropy of n logits against `target` (0 or 1, or a smoothed label), or against
  // per-element targets when targets is not null. Mean over n.
  void bce_logits(Buffer<float>& value, int slot, Buffer<float>& grad, const Buffer<float>& logits,
                  int n, float target, const Buffer<float>* targets = nullptr, LossOptions o = {});

  // Mean squared error of n predictions.
  void mse(Buffer<float>& value, int slot, Buffer<float>& grad, const Buffer<float>& pred,
           const Buffer<float>& target, int n, LossOptions o = {});

  // Softmax cross-entropy of logits (rows, C) against integer labels (rows); label < 0 marks an
  // unannotated frame, which adds nothing. class_weights (C) may be null (all 1). The mean is
  // weighted as PyTorch's CrossEntropyLoss(weight=...): sum w_y * nll / sum w_y.
  void softmax_xent(Buffer<float>& value, int slot, Buffer<float>& grad,
                    const Buffer<float>& logits, const Buffer<int>& labels, int rows, int C,
                    const Buffer<float>* class_weights = nullptr, LossOptions o = {});

  // Continuity penalty (paper eq. 4) of consecutive windows x (T, B, F): the mean over
  // (B-1)*F of (first frame of b - last frame of b-1)^2; 0 when B == 1.
  void continuity(Buffer<float>& value, int slot, Buffer<float>& grad, const Buffer<float>& x,
                  int T, int B, int F, LossOptions o = {});

  // Finger-distance penalty (paper eq. 5) of generated x against real y, both (R, J3) joint
  // triples: the mean over R * P * 3 of the squared difference of fingertip-minus-wrist offsets
  // for the P (fingertip, wrist) joint pairs in pairs (2P joint indices).
  void finger(Buffer<float>& value, int slot, Buffer<float>& grad, const Buffer<float>& x,
              const Buffer<float>& y, int R, int J3, const Buffer<int>& pairs, int P,
              LossOptions o = {});

 private:
  Context& ctx_;
  Reduce reduce_;
  Kernel bce_, mse_, xent_weights_, xent_, continuity_, finger_terms_, finger_grad_;
  Buffer<float> terms_, denom_;
  Replicas* replicas_ = nullptr;
};

}  // namespace gesturecl::nn
