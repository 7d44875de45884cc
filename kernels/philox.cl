// philox.cl: the Philox-4x32-10 counter-based RNG (Salmon et al. 2011, "Parallel random numbers:
// as easy as 1, 2, 3"), shared by every kernel that draws random numbers. It is a pure function
// of (counter, key): a dropout mask keyed by (seed, step, tensor, index) is the same on every
// device and for every work-group size. Prepend this file to a program that uses it.

#define PHILOX_M0 0xD2511F53u
#define PHILOX_M1 0xCD9E8D57u
#define PHILOX_W0 0x9E3779B9u
#define PHILOX_W1 0xBB67AE85u

inline uint4 philox4x32_round(uint4 c, uint2 k) {
  const uint lo0 = PHILOX_M0 * c.x, hi0 = mul_hi(PHILOX_M0, c.x);
  const uint lo1 = PHILOX_M1 * c.z, hi1 = mul_hi(PHILOX_M1, c.z);
  return (uint4)(hi1 ^ c.y ^ k.x, lo1, hi0 ^ c.w ^ k.y, lo0);
}

inline uint4 philox4x32_10(uint4 c, uint2 k) {
  for (int r = 0; r < 9; ++r) {
    c = philox4x32_round(c, k);
    k += (uint2)(PHILOX_W0, PHILOX_W1);
  }
  return philox4x32_round(c, k);
}

// A uniform float in [0, 1) for element `index` of tensor `tensor` at training step `step`:
// counter (index, 0, step, tensor), key (seed low, seed high), 24 bits of the first word.
inline float philox_uniform(uint index, uint step, uint tensor, uint seed_lo, uint seed_hi) {
  const uint4 r = philox4x32_10((uint4)(index, 0u, step, tensor), (uint2)(seed_lo, seed_hi));
  return (float)(r.x >> 8) * (1.0f / 16777216.0f);
}
