// dropout.cl: inverted dropout masks and their application. Built after philox.cl.
//
// A mask element is 0 with probability p and 1/(1-p) otherwise, so that the expectation of
// x * mask is x (Keras and PyTorch semantics). Masks are drawn per (seed, step, tensor, index).

// mask[i] for i < n, 64 values a work-item (i = 64 * id ..): sixteen Philox counters in one
// uint16 each counter word, so the rounds are explicit vector code, and each of the four output
// words gives sixteen consecutive values (PHILOX_WORD_OF in philox.cl). The values are those of
// philox_uniform(i, ...) one at a time; the tail past the last full 64 takes that path. (One
// counter a value, using its first word only, cost four times the rounds: 1.4-1.9 ms a mask of
// 819,200 values.)
#define DROPOUT_STORE(word, at) \
  vstore16(select((float16)keep, (float16)0.0f, convert_float16((word) >> 8) * (1.0f / 16777216.0f) < p), 0, mask + (at))
__kernel void dropout_mask(__global float* mask, const int n, const float p, const uint seed_lo,
                           const uint seed_hi, const uint step, const uint tensor) {
  const int i0 = get_global_id(0) * 64;
  if (i0 >= n) return;
  const float keep = 1.0f / (1.0f - p);
  if (i0 + 64 <= n) {
    uint16 c0 = (uint16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15) + PHILOX_COUNTER_OF((uint)i0);
    uint16 c1 = 0u, c2 = step, c3 = tensor;
    PHILOX4X32_10(c0, c1, c2, c3, seed_lo, seed_hi, 16)
    DROPOUT_STORE(c0, i0);
    DROPOUT_STORE(c1, i0 + 16);
    DROPOUT_STORE(c2, i0 + 32);
    DROPOUT_STORE(c3, i0 + 48);
    return;
  }
  for (int i = i0; i < n; ++i) {
    const float u = philox_uniform((uint)i, step, tensor, seed_lo, seed_hi);
    mask[i] = u < p ? 0.0f : keep;
  }
}
#undef DROPOUT_STORE

// The raw uniforms of dropout_mask, for tests of the generator itself.
__kernel void philox_uniforms(__global float* out, const int n, const uint seed_lo,
                              const uint seed_hi, const uint step, const uint tensor) {
  const int i = get_global_id(0);
  if (i < n) out[i] = philox_uniform((uint)i, step, tensor, seed_lo, seed_hi);
}

// Raw Philox output words for the known-answer test: out[4i..4i+3] = philox(ctr[i], key).
__kernel void philox_words(__global uint* out, __global const uint* counters, const int n,
                           const uint key_lo, const uint key_hi) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const uint4 c = vload4(i, counters);
  vstore4(philox4x32_10(c, (uint2)(key_lo, key_hi)), i, out);
}

// y = x * mask over a sequence, x (T, B, F) and mask (B, F) the same for every time step
// (Keras recurrent-layer dropout); y += x * mask when accumulate != 0. In place (y == x) is
// allowed when accumulate == 0. With T = 1 it is plain element dropout and its backward.
// Work-item (j, t): element j of step t (two dimensions, so no i % BF: with the modulo PoCL did
// not vectorise it, and it ran at a quarter of a plain stream's bandwidth).
__kernel void dropout_apply_seq(__global float* y, __global const float* x,
                                __global const float* mask, const int T, const int BF,
                                const int accumulate) {
  const int j = get_global_id(0);
  const int t = get_global_id(1);
  if (j >= BF || t >= T) return;
  const int i = t * BF + j;
  const float v = x[i] * mask[j];
  if (accumulate) y[i] += v;  // an if, not ?:, so that y is not read when it is not needed
  else y[i] = v;
}
