// rnn.cl: state helpers shared by the LSTM and GRU programs (prepended to lstm.cl / gru.cl).
//
// State slots. A layer keeps its per-step states in (T+1, B, H) buffers with one slot per time
// step and one for the initial state: the forward direction stores step t in slot t+1 and the
// initial state in slot 0; the reverse direction stores step t in slot t and the initial state
// in slot T. Either way, the states a direction read as "previous" are T consecutive slots, so
// the recurrent weight gradient is one GEMM with K = T*B.

// Initial state slot: hs = h0 (if hs given), hd = h0 * mask (the recurrent-dropout copy the
// recurrent GEMM reads), cs = c0 (LSTM). A missing h0 / c0 means zeros; a missing mask means 1.
__kernel void rnn_init_state(__global float* hs, const int hs_off, __global float* hd,
                             const int hd_off, __global float* cs, const int cs_off,
                             __global const float* h0, __global const float* c0,
                             __global const float* mask, const int n) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float h = h0 ? h0[i] : 0.0f;
  if (hs) hs[hs_off + i] = h;
  hd[hd_off + i] = mask ? h * mask[i] : h;
  if (cs) cs[cs_off + i] = c0 ? c0[i] : 0.0f;
}

// Gradient of the initial hidden state after the backward time loop:
// dh0 = carry + mask * dhrec, where dhrec = dG_first * W_hh is the gradient through the
// recurrent product (taken on the dropped copy of h0) and carry the direct path (GRU's z * h).
__kernel void rnn_state_grad(__global float* dh0, __global const float* carry,
                             __global const float* dhrec, __global const float* mask,
                             const int n) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float rec = mask ? dhrec[i] * mask[i] : dhrec[i];
  dh0[i] = carry ? carry[i] + rec : rec;
}

// RNN_PREFETCH(p): a hint to bring the cache line of p in now. The LSTM's fused steps'
// pointwise update reads gates and cells that the input projection or the forward wrote long
// before (13 MB of gates at B 32, T 100, H 256), and its misses waited one after another after
// the recurrent product; hinted before the product, they overlap it (the LSTM's steps 5-20 %
// faster per launch on the AVX2 CPU; the GRU's steps measured slower with the same hints and
// have none). __builtin_prefetch where the host set GESTURECL_NATIVE_PREFETCH (PoCL's CPU
// device: clang to native code, prefetcht0; PoCL's OpenCL prefetch() does nothing); nothing
// elsewhere.
#if GESTURECL_NATIVE_PREFETCH
#define RNN_PREFETCH(p) __builtin_prefetch(p)
#else
#define RNN_PREFETCH(p) ((void)(p))  // evaluated and dropped: no unused-variable warning, no code
#endif

// ---- The gates' activations, scalar and 8- and 16-wide (rnn_sigmoid8, rnn_tanh16, ...).
// exp(x) = 2^n e^r: n = x log2(e) rounded to the nearest integer by adding and subtracting
// 1.5 * 2^23, r = x - n ln 2 (ln 2 in two parts, so r is exact to float), e^r (|r| <= ln2 / 2) by
// its degree-7 Taylor polynomial (error below 1e-8, so the result is within about 2 ulp), and 2^n
// by writing n + 127 into the exponent bits. x is clamped to +-126 ln 2, where sigmoid and tanh
// have saturated in float anyway (no overflow to inf, no denormal scale); the comparisons let NaN
// through. PoCL's exp is a library routine with a software rint, about twice the instructions
// (and a polynomial rounded with rint() or convert_int_rte() was no faster): with it the LSTM's
// fused forward step at B 32, H 256 took 147-158 us, with these 114-144 (minima and medians of
// nine alternating runs), most of what the activations cost a step.
// The multiply-adds are GESTURECL_FMA (fma, or mad on a device without fused multiply-add,
// Context). Unfused, n times the first part of ln 2 is still exact (7 bits times 15) and so is
// the difference with x (Sterbenz), so only the polynomial's roundings add, about an ulp.
// sigmoid(x) = 1 / (1 + exp(-x)); tanh(x) = 2 sigmoid(2x) - 1 (absolute error about 1e-7, so
// relative error grows below |x| of about 1e-5, where tanh(x) = x to float precision anyway).
#define RNN_ACTIVATIONS(N)                                                                 \
  inline float##N rnn_exp##N(float##N x) {                                                \
    x = x > 87.33654475f ? (float##N)87.33654475f : x;                                     \
    x = x < -87.33654475f ? (float##N)-87.33654475f : x;                                   \
    const float##N t = GESTURECL_FMA(x, 1.44269504f, 12582912.0f); /* 1.5 * 2^23 + n */    \
    const float##N n = t - 12582912.0f;                                                    \
    float##N r = GESTURECL_FMA(n, -0.693145751953125f, x);                                 \
    r = GESTURECL_FMA(n, -1.428606765330187e-6f, r);                                       \
    float##N p = GESTURECL_FMA(r, 1.98412698e-4f, 1.38888889e-3f);                         \
    p = GESTURECL_FMA(p, r, 8.33333333e-3f);                                               \
    p = GESTURECL_FMA(p, r, 4.16666667e-2f);                                               \
    p = GESTURECL_FMA(p, r, 1.66666667e-1f);                                               \
    p = GESTURECL_FMA(p, r, 0.5f);                                                         \
    p = GESTURECL_FMA(p, r, 1.0f);                                                         \
    p = GESTURECL_FMA(p, r, 1.0f);                                                         \
    /* (n + 127) << 23: the bits of t above n shift out */                                 \
    return p * as_float##N((as_uint##N(t) + 127u) << 23);                                  \
  }                                                                                        \
  inline float##N rnn_sigmoid##N(const float##N x) { return 1.0f / (1.0f + rnn_exp##N(-x)); } \
  inline float##N rnn_tanh##N(const float##N x) {                                         \
    return 2.0f / (1.0f + rnn_exp##N(-2.0f * x)) - 1.0f;                                   \
  }
RNN_ACTIVATIONS()
RNN_ACTIVATIONS(8)
RNN_ACTIVATIONS(16)
#undef RNN_ACTIVATIONS

// The activations at n points, for tests/rnn_activation_test.cpp: out = [exp | sigmoid | tanh].
__kernel void rnn_activations(__global float* out, __global const float* x, const int n) {
  const int i = get_global_id(0);
  if (i >= n) return;
  out[i] = rnn_exp(x[i]);
  out[n + i] = rnn_sigmoid(x[i]);
  out[2 * n + i] = rnn_tanh(x[i]);
}

// The register tiles of the fused step kernels (lstm.cl, gru.cl), in the two forms of gemm.cl
// (GESTURECL_WIDE_VECTORS, each layer's Context::tile_option): one pass over 8 rows x 32 columns
// by default where a register holds 16 floats (AVX-512), passes of 4 rows x 16 columns
// otherwise (AVX2, GPUs); the tuning may choose either per layer.
// They are inline functions over small structs of float16 accumulators: every loop over rows
// has a constant trip count and is unrolled, so after inlining each accumulator is a register
// (LLVM's SROA splits the struct), as the named variables of the macros these replace were; the
// fused steps measured the same with both (docs/performance-log.md, 2026-12-24). RNN_INLINE
// forces the inlining: PoCL left a plain `inline` tile out of line, its accumulators returned
// through memory.
#define RNN_INLINE inline __attribute__((always_inline))
#if GESTURECL_WIDE_VECTORS
// Rows b0 .. b0+7 of A (row stride lda; rows past B read row B-1) times the 32 columns
// W[k * ldw .. k * ldw + 31] for k < K: lo[r] holds columns 0-15 of row r, hi[r] columns 16-31.
typedef struct {
  float16 lo[8], hi[8];
} RnnTile8x32;

RNN_INLINE RnnTile8x32 rnn_tile_8x32(__global const float* A, const int lda, const int b0, const int B,
                                 __global const float* W, const int ldw, const int K) {
  __global const float* a[8];
  RnnTile8x32 t;
#pragma unroll
  for (int r = 0; r < 8; ++r) {
    a[r] = A + min(b0 + r, B - 1) * lda;
    t.lo[r] = 0.0f;
    t.hi[r] = 0.0f;
  }
  for (int k = 0; k < K; ++k) {
    const float16 w0 = vload16(0, W + k * ldw);
    const float16 w1 = vload16(0, W + k * ldw + 16);
#pragma unroll
    for (int r = 0; r < 8; ++r) {
      const float16 x = (float16)(a[r][k]);
      t.lo[r] = GESTURECL_FMA(x, w0, t.lo[r]);
      t.hi[r] = GESTURECL_FMA(x, w1, t.hi[r]);
    }
  }
  return t;
}

// C (row stride ldc), rows b0 .. b0+7 (rows past B not stored), columns col .. col + 31 =
// rows b0 .. of A times the 32 columns W[k * ldw ..] for k < K: the backward steps' dhrec.
RNN_INLINE void rnn_tile_8x32_into(__global float* C, const int ldc, const int col, __global const float* A,
                               const int lda, const int b0, const int B, __global const float* W,
                               const int ldw, const int K) {
  const RnnTile8x32 t = rnn_tile_8x32(A, lda, b0, B, W, ldw, K);
#pragma unroll
  for (int r = 0; r < 8; ++r) {
    if (b0 + r < B) {
      vstore16(t.lo[r], 0, C + (b0 + r) * ldc + col);
      vstore16(t.hi[r], 0, C + (b0 + r) * ldc + col + 16);
    }
  }
}
#else  // passes of 4 x 16
// Rows rb .. rb+3 of A (row stride lda; rows past B read row B-1) times the 16 columns
// W[k * ldw .. k * ldw + 15] for k < K: q[r] is row rb + r. Four float16 accumulators are 8 of
// AVX2's 16 ymm registers. There, one pass over 8 rows x 32 columns (16 float16, 32 registers;
// the GRU's forward 8 x 48, 48) kept most of its accumulators on the stack, with a load and a
// store beside each FMA, as gemm.cl's did.
typedef struct {
  float16 q[4];
} RnnPass4x16;

RNN_INLINE RnnPass4x16 rnn_pass_4x16(__global const float* A, const int lda, const int rb, const int B,
                                 __global const float* W, const int ldw, const int K) {
  __global const float* a[4];
  RnnPass4x16 p;
#pragma unroll
  for (int r = 0; r < 4; ++r) {
    a[r] = A + min(rb + r, B - 1) * lda;
    p.q[r] = 0.0f;
  }
  for (int k = 0; k < K; ++k) {
    const float16 w = vload16(0, W + k * ldw);
#pragma unroll
    for (int r = 0; r < 4; ++r) p.q[r] = GESTURECL_FMA((float16)(a[r][k]), w, p.q[r]);
  }
  return p;
}

// C (row stride ldc), rows b0 .. b0+7 (rows past B not stored), columns col .. col + 31 =
// rows b0 .. of A times the 32 columns W[k * ldw ..] for k < K, in passes of 4 x 16 (rows 4-7
// not computed past the batch's end): the backward steps' dhrec.
RNN_INLINE void rnn_tile_8x32_into(__global float* C, const int ldc, const int col, __global const float* A,
                               const int lda, const int b0, const int B, __global const float* W,
                               const int ldw, const int K) {
  for (int rb = b0; rb < min(b0 + 8, B); rb += 4) {
    for (int h = 0; h < 32; h += 16) {
      const RnnPass4x16 p = rnn_pass_4x16(A, lda, rb, B, W + h, ldw, K);
#pragma unroll
      for (int r = 0; r < 4; ++r) {
        if (rb + r < B) vstore16(p.q[r], 0, C + (rb + r) * ldc + col + h);
      }
    }
  }
}
#endif

// ---- The SIMT shape of the fused steps (lstm_forward_step_simt, ..., Context::recurrent_steps):
// each work-item holds one hidden unit j (global id 0) of up to RNN_SIMT_RPI sequences, in
// work-groups of (units, rows) = local sizes (0, 1), at most RNN_SIMT_UNITS x RNN_SIMT_ROWS, so
// that neighbouring lanes hold neighbouring units: they read neighbouring weights and write
// neighbouring gates, cells and states, while a row of lanes shares each element of the states
// it multiplies. Work-group g (global id 1's group) covers sequences g * wy * R .. + wy * R - 1,
// lane ly those ly + i * wy for i < R, where R = ceil(B / global size 1), at most the kernel's
// RNN_SIMT_FWD_RPI or RNN_SIMT_BWD_RPI: the host launches ceil(B / that) rows of work-items
// (Recurrent::simt_grid), so R is that many where the batch allows (R rows share each weight a
// lane loads: R x Q multiply-adds per R + Q loads instead of Q per 1 + Q), fewer for small
// batches (R = 1 at B = 1, generation). Each work-item
// does the recurrent product for its rows' Q outputs (the LSTM forward's four gates, the GRU's
// three, the backward's one dhrec), then its step's pointwise update in registers: one launch a
// step, as the CPU shape.
//   RNN_SIMT_LOCAL 1 (local memory on chip: GPUs): the work-group cooperates on the product.
//     Per slice of RNN_SIMT_TK along k it stages its rows' slice of A (wy * R x TK) and the slice
//     of W its lanes need (TK x Q x wx) in local memory, each element read from global memory
//     once per work-group instead of once per lane; a barrier, the slice's multiply-adds out of
//     local memory, a barrier.
//   RNN_SIMT_LOCAL 0 (local memory in global memory: llvmpipe): each lane reads its operands
//     directly, as gemm_simt.cl's direct form.
// The host takes the GEMM's choice (Context::gemm_simt().local, gemm.simt_local). Lanes past
// the batch or the width read the last row or unit and store nothing; every lane reaches every
// barrier (the callers branch on has_next only, the same for the whole launch).
#ifndef RNN_SIMT_LOCAL
#define RNN_SIMT_LOCAL 0
#endif
#define RNN_SIMT_UNITS 64  // work-items along the units, at most (the host's Recurrent::simt_local)
#define RNN_SIMT_ROWS 16   // and down the batch
#define RNN_SIMT_TK 16     // the k depth of a staged slice
// Sequences per work-item, at most, of the forward and the backward steps: the host's
// (Recurrent::simt_rows_per_item, passed as build options by Recurrent::step_options), 1 in a
// program built without them.
#ifndef RNN_SIMT_FWD_RPI
#define RNN_SIMT_FWD_RPI 1
#endif
#ifndef RNN_SIMT_BWD_RPI
#define RNN_SIMT_BWD_RPI 1
#endif

// This work-item's sequences: R (at most RMAX) and the first, b(i) = rnn_simt_row0(R) + i *
// get_local_size(1).
inline int rnn_simt_rpi(const int B, const int RMAX) {
  return min((B + (int)get_global_size(1) - 1) / (int)get_global_size(1), RMAX);
}
inline int rnn_simt_row0(const int R) { return (int)get_group_id(1) * (int)get_local_size(1) * R + (int)get_local_id(1); }

// rnn_simt_product_NAME: acc[i][q] = sum_k A[b(i) * lda + k] * W[k * ldw + q * qs + j] for
// i < R (rows past R zero), q < Q, k < K, with the rows b(i) clamped to B - 1 and this lane's
// unit j to N - 1; R at most RMAX. As and Ws: the kernel's local slices (RNN_SIMT_ROWS * RMAX *
// TK and TK * Q * RNN_SIMT_UNITS floats).
#define RNN_SIMT_PRODUCT(NAME, RNN_SIMT_RPI, Q)                                                     \
  RNN_INLINE void rnn_simt_product_##NAME(float acc[RNN_SIMT_RPI][Q], __global const float* A, const int lda, \
                                      const int B, __global const float* W, const int ldw, const int qs, \
                                      const int K, const int N, __local float* As, __local float* Ws) { \
    const int lx = get_local_id(0), ly = get_local_id(1);                                          \
    const int wx = get_local_size(0), wy = get_local_size(1);                                      \
    const int j = min((int)get_global_id(0), N - 1);                                               \
    const int R = rnn_simt_rpi(B, RNN_SIMT_RPI), b0 = rnn_simt_row0(R);                            \
    int row[RNN_SIMT_RPI];                                                                         \
    _Pragma("unroll") for (int i = 0; i < RNN_SIMT_RPI; ++i) {                                     \
      row[i] = min(b0 + i * wy, B - 1) * lda;                                                      \
      _Pragma("unroll") for (int q = 0; q < Q; ++q) acc[i][q] = 0.0f;                              \
    }                                                                                              \
    if (RNN_SIMT_LOCAL) {                                                                          \
      for (int k0 = 0; k0 < K; k0 += RNN_SIMT_TK) {                                                \
        for (int i = 0; i < R; ++i) {                                                              \
          for (int kk = lx; kk < RNN_SIMT_TK; kk += wx) {                                          \
            const int k = k0 + kk;                                                                 \
            As[(i * wy + ly) * RNN_SIMT_TK + kk] = k < K ? A[row[i] + k] : 0.0f;                   \
          }                                                                                        \
        }                                                                                          \
        for (int kk = ly; kk < RNN_SIMT_TK; kk += wy) {                                            \
          const int k = min(k0 + kk, K - 1);                                                       \
          _Pragma("unroll") for (int q = 0; q < Q; ++q) Ws[(kk * Q + q) * wx + lx] = W[k * ldw + q * qs + j]; \
        }                                                                                          \
        barrier(CLK_LOCAL_MEM_FENCE);                                                              \
        for (int kk = 0; kk < RNN_SIMT_TK; ++kk) {                                                 \
          float w[Q];                                                                              \
          _Pragma("unroll") for (int q = 0; q < Q; ++q) w[q] = Ws[(kk * Q + q) * wx + lx];          \
          _Pragma("unroll") for (int i = 0; i < RNN_SIMT_RPI; ++i) {                               \
            if (i < R) {                                                                           \
              const float a = As[(i * wy + ly) * RNN_SIMT_TK + kk];                                \
              _Pragma("unroll") for (int q = 0; q < Q; ++q) acc[i][q] = GESTURECL_FMA(a, w[q], acc[i][q]); \
            }                                                                                      \
          }                                                                                        \
        }                                                                                          \
        barrier(CLK_LOCAL_MEM_FENCE);                                                              \
      }                                                                                            \
    } else {                                                                                       \
      for (int k = 0; k < K; ++k) {                                                                \
        float w[Q];                                                                                \
        _Pragma("unroll") for (int q = 0; q < Q; ++q) w[q] = W[k * ldw + q * qs + j];              \
        _Pragma("unroll") for (int i = 0; i < RNN_SIMT_RPI; ++i) {                                 \
          if (i < R) {                                                                             \
            const float a = A[row[i] + k];                                                         \
            _Pragma("unroll") for (int q = 0; q < Q; ++q) acc[i][q] = GESTURECL_FMA(a, w[q], acc[i][q]); \
          }                                                                                        \
        }                                                                                          \
      }                                                                                            \
    }                                                                                              \
  }
RNN_SIMT_PRODUCT(lstm_forward, RNN_SIMT_FWD_RPI, 4)
RNN_SIMT_PRODUCT(gru_forward, RNN_SIMT_FWD_RPI, 3)
RNN_SIMT_PRODUCT(backward, RNN_SIMT_BWD_RPI, 1)
#undef RNN_SIMT_PRODUCT
