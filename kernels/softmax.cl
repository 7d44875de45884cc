// softmax.cl: softmax over the C classes of every row (frame), and its backward
// dx = y * (dy - sum_c dy * y). One work-item per row; the max is subtracted for stability.

__kernel void softmax_forward(__global float* y, __global const float* x, const int rows,
                              const int C) {
  const int r = get_global_id(0);
  if (r >= rows) return;
  __global const float* xr = x + r * C;
  __global float* yr = y + r * C;
  float m = xr[0];
  for (int c = 1; c < C; ++c) m = fmax(m, xr[c]);
  float s = 0.0f;
  for (int c = 0; c < C; ++c) s += exp(xr[c] - m);
  const float inv = 1.0f / s;
  for (int c = 0; c < C; ++c) yr[c] = exp(xr[c] - m) * inv;
}

__kernel void softmax_backward(__global float* dx, __global const float* dy,
                               __global const float* y, const int rows, const int C) {
  const int r = get_global_id(0);
  if (r >= rows) return;
  float dot = 0.0f;
  for (int c = 0; c < C; ++c) dot += dy[r * C + c] * y[r * C + c];
  for (int c = 0; c < C; ++c) dx[r * C + c] = y[r * C + c] * (dy[r * C + c] - dot);
}
