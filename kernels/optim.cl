// optim.cl: optimizer steps and global-norm clipping, elementwise over one parameter tensor of
// n values. (Gradients are zeroed with tensor.cl's fill_value.)
//
// A step that meets a gradient that is not finite (a NaN or an infinity: a fault, or a
// diverged run) records the parameter's index `tag` in nonfinite[0], the least of them
// (atomic_min), so the host can stop naming the tensor; the update itself is the same
// arithmetic either way.

// RMSprop with Keras semantics: v = rho v + (1 - rho) g^2; p -= lr g / (sqrt(v) + eps)
// (eps outside the square root).
__kernel void rmsprop_step(__global float* p, __global const float* g, __global float* v,
                           const int n, const float lr, const float rho, const float eps,
                           __global int* nonfinite, const int tag) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float gi = g[i];
  if (!isfinite(gi)) atomic_min(nonfinite, tag);
  const float vi = rho * v[i] + (1.0f - rho) * gi * gi;
  v[i] = vi;
  p[i] -= lr * gi / (sqrt(vi) + eps);
}

// Adam (Kingma & Ba 2015, as PyTorch): m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2;
// p -= lr (m / bc1) / (sqrt(v / bc2) + eps), with bc1 = 1 - b1^t and bc2 = 1 - b2^t from the
// host (t is the step number, counted from 1).
__kernel void adam_step(__global float* p, __global const float* g, __global float* m,
                        __global float* v, const int n, const float lr, const float b1,
                        const float b2, const float eps, const float bc1, const float bc2,
                        __global int* nonfinite, const int tag) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float gi = g[i];
  if (!isfinite(gi)) atomic_min(nonfinite, tag);
  const float mi = b1 * m[i] + (1.0f - b1) * gi;
  const float vi = b2 * v[i] + (1.0f - b2) * gi * gi;
  m[i] = mi;
  v[i] = vi;
  p[i] -= lr * (mi / bc1) / (sqrt(vi / bc2) + eps);
}

// scale[0] = max_norm / norm when the global norm sqrt(sum_k sums[k]) exceeds max_norm, else 1.
// sums holds the squared norm of each parameter's gradient (reduce.cl). One work-item.
__kernel void clip_scale(__global float* scale, __global const float* sums, const int count,
                         const float max_norm) {
  if (get_global_id(0) != 0) return;
  float s = 0.0f;
  for (int k = 0; k < count; ++k) s += sums[k];
  const float norm = sqrt(s);
  scale[0] = norm > max_norm ? max_norm / norm : 1.0f;
}

// g *= scale[0], the scale computed on the device (no host round trip).
__kernel void scale_by(__global float* g, const int n, __global const float* scale) {
  const int i = get_global_id(0);
  if (i < n) g[i] *= scale[0];
}
