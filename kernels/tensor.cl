// tensor.cl: layout and reduction helpers the layers share.

// x[i] = value for i < n: zeroing gradients and state carries on the device, without a host
// transfer (and, unlike clEnqueueFillBuffer, counted as initialised by oclgrind).
__kernel void fill_value(__global float* x, const int n, const float value) {
  const int i = get_global_id(0);
  if (i < n) x[i] = value;
}

// out (cols, rows) = in (rows, cols)^T, in read at element in_off with row stride ld_in. Used to
// give the GEMMs the layout they read fastest: the weights once per layer call (PyTorch keeps
// W as (out, in)), and the strided operand of a TN or NT product.
__kernel void transpose(__global float* out, __global const float* in, const int in_off,
                        const int ld_in, const int rows, const int cols) {
  const int c = get_global_id(0);
  const int r = get_global_id(1);
  if (c < cols && r < rows) out[c * rows + r] = in[in_off + r * ld_in + c];
}

// out[j] = beta * out[j] + sum_r in[r * cols + j] for j < cols: bias gradients over all T*B
// rows. One work-item per column adds the rows in order, so the result has the same bits on
// every run and device (no atomics, no data-dependent order). When beta == 0, out is not read.
__kernel void sum_rows(__global float* out, __global const float* in, const int rows,
                       const int cols, const float beta) {
  const int j = get_global_id(0);
  if (j >= cols) return;
  float s = 0.0f;
  for (int r = 0; r < rows; ++r) s += in[r * cols + j];
  if (beta != 0.0f) out[j] = beta * out[j] + s;  // out is not read when beta == 0
  else out[j] = s;
}

// Copies a (rows, cols) block: out[r * ld_out + out_off + c] = in[r * ld_in + in_off + c]
// (+= when accumulate != 0). Concatenation along features and its backward.
__kernel void copy_block(__global float* out, const int out_off, const int ld_out,
                         __global const float* in, const int in_off, const int ld_in,
                         const int rows, const int cols, const int accumulate) {
  const int c = get_global_id(0);
  const int r = get_global_id(1);
  if (c >= cols || r >= rows) return;
  const float v = in[r * ld_in + in_off + c];
  __global float* o = out + r * ld_out + out_off + c;
  if (accumulate) *o += v;  // out is not read when not accumulating
  else *o = v;
}
