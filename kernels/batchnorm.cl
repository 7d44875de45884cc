// batchnorm.cl: batch normalisation per feature over all rows (rows = B*T of a (T, B, F)
// sequence, or B of a (B, F) batch). x is (R, F), row-major. One work-item per feature loops
// over the rows in order (deterministic); consecutive work-items are consecutive features, so
// the row loads vectorise.
//   training:  mean, var (biased) from the batch; y = gamma (x - mean) / sqrt(var + eps) + beta;
//              running = momentum * running + (1 - momentum) * batch   (Keras' convention)
//   inference: the running statistics instead.

// Training forward. Writes y, the per-feature mean and 1/sqrt(var + eps) for backward, and
// updates the running statistics.
__kernel void batchnorm_forward_train(__global float* y, __global const float* x,
                                      __global const float* gamma, __global const float* beta,
                                      __global float* mean_out, __global float* inv_std_out,
                                      __global float* running_mean, __global float* running_var,
                                      const int R, const int F, const float momentum,
                                      const float eps) {
  const int f = get_global_id(0);
  if (f >= F) return;
  float s = 0.0f;
  for (int r = 0; r < R; ++r) s += x[r * F + f];
  const float mean = s / R;
  float ss = 0.0f;
  for (int r = 0; r < R; ++r) {
    const float d = x[r * F + f] - mean;
    ss += d * d;
  }
  const float var = ss / R;
  const float inv_std = rsqrt(var + eps);
  const float g = gamma[f], b = beta[f];
  for (int r = 0; r < R; ++r) y[r * F + f] = g * (x[r * F + f] - mean) * inv_std + b;
  mean_out[f] = mean;
  inv_std_out[f] = inv_std;
  running_mean[f] = momentum * running_mean[f] + (1.0f - momentum) * mean;
  running_var[f] = momentum * running_var[f] + (1.0f - momentum) * var;
}

// Inference forward with the running statistics. Writes mean and 1/sqrt(var + eps) as used.
__kernel void batchnorm_forward_infer(__global float* y, __global const float* x,
                                      __global const float* gamma, __global const float* beta,
                                      __global float* mean_out, __global float* inv_std_out,
                                      __global const float* running_mean,
                                      __global const float* running_var, const int R,
                                      const int F, const float eps) {
  const int f = get_global_id(0);
  if (f >= F) return;
  const float mean = running_mean[f], inv_std = rsqrt(running_var[f] + eps);
  const float g = gamma[f], b = beta[f];
  for (int r = 0; r < R; ++r) y[r * F + f] = g * (x[r * F + f] - mean) * inv_std + b;
  mean_out[f] = mean;
  inv_std_out[f] = inv_std;
}

// Backward. dgamma += sum dy * xhat, dbeta += sum dy. dx: in training mode the statistics
// depend on x,
//   dx = gamma * inv_std / R * (R dy - sum dy - xhat * sum(dy * xhat)),
// in inference mode they are constants: dx = gamma * inv_std * dy.
__kernel void batchnorm_backward(__global float* dx, __global const float* dy,
                                 __global const float* x, __global const float* gamma,
                                 __global const float* mean, __global const float* inv_std,
                                 __global float* dgamma, __global float* dbeta, const int R,
                                 const int F, const int training) {
  const int f = get_global_id(0);
  if (f >= F) return;
  const float m = mean[f], is = inv_std[f], g = gamma[f];
  float sum_dy = 0.0f, sum_dy_xhat = 0.0f;
  for (int r = 0; r < R; ++r) {
    const float d = dy[r * F + f];
    sum_dy += d;
    sum_dy_xhat += d * (x[r * F + f] - m) * is;
  }
  dgamma[f] += sum_dy_xhat;
  dbeta[f] += sum_dy;
  if (dx == 0) return;
  if (training) {
    const float k = g * is / R;
    for (int r = 0; r < R; ++r) {
      const float xhat = (x[r * F + f] - m) * is;
      dx[r * F + f] = k * (R * dy[r * F + f] - sum_dy - xhat * sum_dy_xhat);
    }
  } else {
    for (int r = 0; r < R; ++r) dx[r * F + f] = g * is * dy[r * F + f];
  }
}
