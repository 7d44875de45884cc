// philox.cl: the Philox-4x32-10 counter-based RNG (Salmon et al. 2011, "Parallel random numbers:
// as easy as 1, 2, 3"), shared by every kernel that draws random numbers. It is a pure function
// of (counter, key): a dropout mask keyed by (seed, step, tensor, index) is the same on every
// device and for every work-group size. Prepend this file to a program that uses it.

#define PHILOX_M0 0xD2511F53u
#define PHILOX_M1 0xCD9E8D57u
#define PHILOX_W0 0x9E3779B9u
#define PHILOX_W1 0xBB67AE85u

// One round on the four counter words c0..c3, each a uint or a uintN (N in the suffix `V`:
// empty for scalars, 16 for sixteen counters at once). The 32x32 -> 64-bit products give
// mul_hi's high word and the low word together. Written on scalars and explicit vectors, not
// uint4 and mul_hi: PoCL did not vectorise that form, and a mask cost 20-40 ns a value.
#define PHILOX_ROUND(c0, c1, c2, c3, k0, k1, V)                                          \
  {                                                                                      \
    const ulong##V p0 = convert_ulong##V(c0) * (ulong)PHILOX_M0;                         \
    const ulong##V p1 = convert_ulong##V(c2) * (ulong)PHILOX_M1;                         \
    const uint##V n0 = convert_uint##V(p1 >> 32) ^ c1 ^ k0;                              \
    const uint##V n2 = convert_uint##V(p0 >> 32) ^ c3 ^ k1;                              \
    c1 = convert_uint##V(p1);                                                            \
    c3 = convert_uint##V(p0);                                                            \
    c0 = n0;                                                                             \
    c2 = n2;                                                                             \
  }

// Philox-4x32-10 of counters (c0..c3) under key (key0, key1), in place: ten rounds with the
// key bumped by the Weyl constants between them.
#define PHILOX4X32_10(c0, c1, c2, c3, key0, key1, V)                                  \
  {                                                                                   \
    uint k0 = key0, k1 = key1;                                                        \
    for (int r_ = 0; r_ < 9; ++r_) {                                                  \
      PHILOX_ROUND(c0, c1, c2, c3, k0, k1, V)                                         \
      k0 += PHILOX_W0;                                                                \
      k1 += PHILOX_W1;                                                                \
    }                                                                                 \
    PHILOX_ROUND(c0, c1, c2, c3, k0, k1, V)                                           \
  }

inline uint4 philox4x32_10(uint4 c, uint2 k) {
  uint c0 = c.x, c1 = c.y, c2 = c.z, c3 = c.w;
  PHILOX4X32_10(c0, c1, c2, c3, k.x, k.y, )
  return (uint4)(c0, c1, c2, c3);
}

// Which Philox output gives element `index` of a tensor: all four words of every call are used.
// In each block of 64 elements, elements 16w .. 16w+15 take word w of the block's sixteen
// counters, so a work-item of dropout_mask runs sixteen counters as uint16 vectors and stores
// each output word's vector with one vstore16 (counter word 0: (index / 64) * 16 + index % 16).
#define PHILOX_COUNTER_OF(index) (((index) / 64u) * 16u + (index) % 16u)
#define PHILOX_WORD_OF(index) (((index) % 64u) / 16u)

// A uniform float in [0, 1) for element `index` of tensor `tensor` at training step `step`:
// counter (PHILOX_COUNTER_OF(index), 0, step, tensor), key (seed low, seed high), 24 bits of
// word PHILOX_WORD_OF(index).
inline float philox_uniform(uint index, uint step, uint tensor, uint seed_lo, uint seed_hi) {
  uint c0 = PHILOX_COUNTER_OF(index), c1 = 0u, c2 = step, c3 = tensor;
  PHILOX4X32_10(c0, c1, c2, c3, seed_lo, seed_hi, )
  // The word through a uint4's components: oclgrind 21.10 returned c3 for w == 0 from the chain
  // w == 0u ? c0 : w == 1u ? c1 : w == 2u ? c2 : c3 (PoCL and the host agreed on c0).
  const uint w = PHILOX_WORD_OF(index);
  const uint4 all = (uint4)(c0, c1, c2, c3);
  const uint word = w < 2u ? (w == 0u ? all.x : all.y) : (w == 2u ? all.z : all.w);
  return (float)(word >> 8) * (1.0f / 16777216.0f);
}
