// loss.cl: the training losses. Each kernel writes per-element loss terms (summed afterwards by
// reduce.cl, deterministically) and the gradient w.r.t. its input, scaled by `weight` and
// written (accumulate == 0) or added (accumulate != 0), so that a generator step can sum
// several objectives into one gradient buffer. Reported values are unweighted means.

// Binary cross-entropy on logits z against targets t (targets[i], or the scalar target when
// targets is null): loss = max(z, 0) - z t + log(1 + exp(-|z|)), stable for any |z|;
// d loss / dz = sigmoid(z) - t. Mean over n.
__kernel void bce_logits(__global float* terms, __global float* grad, __global const float* z,
                         __global const float* targets, const float target, const int n,
                         const float weight, const int accumulate) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float v = z[i], t = targets ? targets[i] : target;
  terms[i] = fmax(v, 0.0f) - v * t + log1p(exp(-fabs(v)));
  const float sig = v >= 0.0f ? 1.0f / (1.0f + exp(-v)) : exp(v) / (1.0f + exp(v));
  const float g = weight * (sig - t) / n;
  if (accumulate) grad[i] += g;
  else grad[i] = g;
}

// Mean squared error over n values: loss = (p - t)^2, d/dp = 2 (p - t).
__kernel void mse(__global float* terms, __global float* grad, __global const float* pred,
                  __global const float* target, const int n, const float weight,
                  const int accumulate) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float d = pred[i] - target[i];
  terms[i] = d * d;
  const float g = weight * 2.0f * d / n;
  if (accumulate) grad[i] += g;
  else grad[i] = g;
}

// The class weight of every row's label (0 for unlabelled rows, label < 0): summed, the
// denominator of the weighted cross-entropy mean (PyTorch's CrossEntropyLoss(weight=...)).
__kernel void xent_row_weights(__global float* w, __global const int* labels,
                               __global const float* class_weights, const int rows) {
  const int r = get_global_id(0);
  if (r >= rows) return;
  const int y = labels[r];
  w[r] = y < 0 ? 0.0f : (class_weights ? class_weights[y] : 1.0f);
}

// Softmax cross-entropy on logits (rows, C) with integer labels: term = w_y * -log softmax(z)_y,
// gradient w_y (softmax(z) - onehot(y)) / denom, where denom = sum of the row weights (on the
// device, from xent_row_weights). Rows with label < 0 (unannotated time) add nothing.
__kernel void softmax_xent(__global float* terms, __global float* grad, __global const float* z,
                           __global const int* labels, __global const float* class_weights,
                           __global const float* denom, const int rows, const int C,
                           const float weight, const int accumulate) {
  const int r = get_global_id(0);
  if (r >= rows) return;
  const int y = labels[r];
  const float w = y < 0 ? 0.0f : (class_weights ? class_weights[y] : 1.0f);
  __global const float* zr = z + r * C;
  float m = zr[0];
  for (int c = 1; c < C; ++c) m = fmax(m, zr[c]);
  float s = 0.0f;
  for (int c = 0; c < C; ++c) s += exp(zr[c] - m);
  const float log_s = log(s);
  terms[r] = y < 0 ? 0.0f : w * (log_s - (zr[y] - m));
  const float k = denom[0] > 0.0f ? weight * w / denom[0] : 0.0f;
  for (int c = 0; c < C; ++c) {
    const float g = k * (exp(zr[c] - m - log_s) - (c == y ? 1.0f : 0.0f));
    if (accumulate) grad[r * C + c] += g;
    else grad[r * C + c] = g;
  }
}

// Continuity penalty (paper eq. 4) over a batch of consecutive windows x (T, B, F): the squared
// distance between the first frame of sequence b and the last frame of sequence b-1, for
// b = 1 .. B-1 (zero for the first sequence); the mean over the (B-1)*F values. terms is (B, F)
// (row 0 stays 0). Work-item (f, b, t) covers all of x for the gradient. (Indices come from a
// 3-D range rather than divisions: oclgrind cannot run the "freeze" that LLVM puts on a
// division/remainder pair.)
__kernel void continuity(__global float* terms, __global float* grad, __global const float* x,
                         const int T, const int B, const int F, const float weight,
                         const int accumulate) {
  const int f = get_global_id(0), b = get_global_id(1), t = get_global_id(2);
  if (f >= F || b >= B || t >= T) return;
  const int i = (t * B + b) * F + f;
  const float n = (float)((B - 1) * F);
  float g = 0.0f;
  if (t == 0 && b >= 1) {
    const float d = x[b * F + f] - x[((T - 1) * B + b - 1) * F + f];
    g += 2.0f * d / n;
    terms[b * F + f] = d * d;
  }
  if (t == 0 && b == 0) terms[f] = 0.0f;
  if (t == T - 1 && b + 1 < B) {
    const float d = x[(b + 1) * F + f] - x[((T - 1) * B + b) * F + f];
    g -= 2.0f * d / n;
  }
  g *= weight;
  if (accumulate) grad[i] += g;
  else grad[i] = g;
}

// Finger-distance penalty (paper eq. 5): for each (fingertip, wrist) pair p and axis c, the
// offset D = x[3 tip + c] - x[3 wrist + c] of generated motion x against the same offset of
// real motion y, both (R, J3) with joints as x, y, z triples; the mean over R * P * 3 of
// (D_gen - D_real)^2. terms is (R, P, 3), work-item (c, p, r); the gradient covers all of x
// (R, J3), work-item (c, joint, r): a joint gets + from the pairs where it is the tip and -
// where it is the wrist, summed in pair order.
__kernel void finger_terms(__global float* terms, __global const float* x,
                           __global const float* y, __global const int* pairs, const int P,
                           const int R, const int J3) {
  const int c = get_global_id(0), p = get_global_id(1), r = get_global_id(2);
  if (c >= 3 || p >= P || r >= R) return;
  const int i = (r * P + p) * 3 + c;
  const int tip = pairs[2 * p] * 3 + c, wrist = pairs[2 * p + 1] * 3 + c;
  const float d = (x[r * J3 + tip] - x[r * J3 + wrist]) - (y[r * J3 + tip] - y[r * J3 + wrist]);
  terms[i] = d * d;
}

__kernel void finger_grad(__global float* grad, __global const float* x, __global const float* y,
                          __global const int* pairs, const int P, const int R, const int J3,
                          const float weight, const int accumulate) {
  const int c = get_global_id(0), joint = get_global_id(1), r = get_global_id(2);
  if (c >= 3 || joint * 3 >= J3 || r >= R) return;
  const int i = r * J3 + joint * 3 + c;
  const float n = (float)(R * P * 3);
  float g = 0.0f;
  for (int p = 0; p < P; ++p) {
    const int tip = pairs[2 * p], wrist = pairs[2 * p + 1];
    if (tip != joint && wrist != joint) continue;
    const int a = tip * 3 + c, b = wrist * 3 + c;
    const float d = (x[r * J3 + a] - x[r * J3 + b]) - (y[r * J3 + a] - y[r * J3 + b]);
    if (tip == joint) g += 2.0f * d / n;
    if (wrist == joint) g -= 2.0f * d / n;
  }
  g *= weight;
  if (accumulate) grad[i] += g;
  else grad[i] = g;
}
