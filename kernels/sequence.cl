// sequence.cl: helpers over time-major sequences (T, B, F), each with its backward.

// Per-frame offsets (the input of the phase classifier and the displacement discriminator):
// out[t] = x[t] - x[t-1] for t >= 1 and out[0] = 0, so the sequence keeps its T frames.
// BF = B * F values per frame.
__kernel void frame_offsets_forward(__global float* out, __global const float* x, const int T,
                                    const int BF) {
  const int i = get_global_id(0);
  if (i >= T * BF) return;
  out[i] = i < BF ? 0.0f : x[i] - x[i - BF];
}

// dx[t] = dy[t] (t >= 1) - dy[t+1] (t + 1 < T).
__kernel void frame_offsets_backward(__global float* dx, __global const float* dy, const int T,
                                     const int BF, const int accumulate) {
  const int i = get_global_id(0);
  if (i >= T * BF) return;
  float g = i < BF ? 0.0f : dy[i];
  if (i + BF < T * BF) g -= dy[i + BF];
  if (accumulate) dx[i] += g;
  else dx[i] = g;
}

// out[r, k] = x[r, index[k]]: a subset of columns (the 16 arm and hand joints' x, y, z out of
// the 21 joints'). x is (R, F_in), out (R, F_out).
__kernel void gather_columns(__global float* out, __global const float* x,
                             __global const int* index, const int R, const int F_in,
                             const int F_out) {
  const int k = get_global_id(0);
  const int r = get_global_id(1);
  if (k >= F_out || r >= R) return;
  out[r * F_out + k] = x[r * F_in + index[k]];
}

// The backward of gather_columns: dx[r, j] = sum of dy[r, k] over the k with index[k] == j
// (0 for columns not gathered), in k order. Written, or added when accumulate != 0.
__kernel void scatter_columns(__global float* dx, __global const float* dy,
                              __global const int* index, const int R, const int F_in,
                              const int F_out, const int accumulate) {
  const int j = get_global_id(0);
  const int r = get_global_id(1);
  if (j >= F_in || r >= R) return;
  float g = 0.0f;
  for (int k = 0; k < F_out; ++k) {
    if (index[k] == j) g += dy[r * F_out + k];
  }
  if (accumulate) dx[r * F_in + j] += g;
  else dx[r * F_in + j] = g;
}

// out[t] = x[T-1-t]. Its own backward. Work-item (j, t) of a 2-D range (no division: see
// loss.cl's continuity on oclgrind and "freeze").
__kernel void reverse_time(__global float* out, __global const float* x, const int T,
                           const int BF) {
  const int j = get_global_id(0), t = get_global_id(1);
  if (j >= BF || t >= T) return;
  out[t * BF + j] = x[(T - 1 - t) * BF + j];
}

// The backward of selecting step t of x (T, B, F) (a copy_block of (B, F)): dx is dy at step t
// and 0 elsewhere (or dy added at step t when accumulate != 0).
// Work-item (j, step) of a 2-D range.
__kernel void select_step_backward(__global float* dx, __global const float* dy, const int t,
                                   const int T, const int BF, const int accumulate) {
  const int j = get_global_id(0), step = get_global_id(1);
  if (j >= BF || step >= T) return;
  const float g = step == t ? dy[j] : 0.0f;
  if (accumulate) dx[step * BF + j] += g;
  else dx[step * BF + j] = g;
}

// out (D1, D0, F) = x (D0, D1, F) with the two leading axes swapped: time-major (T, B, F) to
// batch-major (B, T, F) (the minibatch discriminator sees each sequence's T frames as one row),
// and back with D0 and D1 exchanged, which is also its backward.
__kernel void swap_leading_axes(__global float* out, __global const float* x, const int D0,
                                const int D1, const int F) {
  const int f = get_global_id(0);
  const int j = get_global_id(1);
  const int i = get_global_id(2);
  if (f >= F || j >= D1 || i >= D0) return;
  out[(j * D0 + i) * F + f] = x[(i * D1 + j) * F + f];
}

// out[r, c] = x[r, c] * scale[c] (added when accumulate != 0) for x (R, F): de-normalising
// motion by its per-feature deviation (the finger penalty of eq. 5 is a distance in the
// skeleton's units), and the backward of that map (dx = dy * scale).
__kernel void scale_columns(__global float* out, __global const float* x,
                            __global const float* scale, const int R, const int F,
                            const int accumulate) {
  const int c = get_global_id(0);
  const int r = get_global_id(1);
  if (c >= F || r >= R) return;
  const float v = x[r * F + c] * scale[c];
  if (accumulate) out[r * F + c] += v;
  else out[r * F + c] = v;
}
