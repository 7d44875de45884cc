// reduce.cl: deterministic sums. A sum over n values is split into a fixed number P of
// contiguous chunks (P chosen by the host from n alone, never from the device), each summed in
// order by one work-item; then one work-item adds the P partial sums in order. The result has
// the same bits on every rerun, device and work-group size. No atomics.

// partials[p] = sum of in[i] (or in[i]^2 when square != 0) for i in chunk p.
__kernel void reduce_partial(__global float* partials, __global const float* in, const int n,
                             const int chunk, const int P, const int square) {
  const int p = get_global_id(0);
  if (p >= P) return;
  const int begin = p * chunk, end = min(n, begin + chunk);
  float s = 0.0f;
  for (int i = begin; i < end; ++i) s += square ? in[i] * in[i] : in[i];
  partials[p] = s;
}

// out[slot] = scale * sum_p partials[p] / divisor[0] (+ out[slot] when accumulate != 0). A null
// divisor means 1; a zero divisor gives 0 (a loss over no labelled frames). One work-item.
__kernel void reduce_final(__global float* out, const int slot, __global const float* partials,
                           const int P, const float scale, __global const float* divisor,
                           const int accumulate) {
  if (get_global_id(0) != 0) return;
  float s = 0.0f;
  for (int p = 0; p < P; ++p) s += partials[p];
  float v = scale * s;
  if (divisor) v = divisor[0] > 0.0f ? v / divisor[0] : 0.0f;
  if (accumulate) out[slot] += v;
  else out[slot] = v;
}

// terms[i] = 1 when the discriminator's logit is on the side of its target (logit > 0 for
// target 1, logit <= 0 for target 0), else 0: summed and scaled by 1/n, the accuracy.
__kernel void binary_accuracy_terms(__global float* terms, __global const float* logits,
                                    const float target, const int n) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const int predicted = logits[i] > 0.0f ? 1 : 0;
  terms[i] = predicted == (target > 0.5f ? 1 : 0) ? 1.0f : 0.0f;
}
