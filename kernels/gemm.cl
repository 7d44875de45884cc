// gemm.cl: C = alpha * op(A) * op(B) + beta * C + bias, row-major, in the three forms the layers
// need:
//   gemm_nn  C(M,N) = A(M,K)   * B(K,N)      input projections with transposed weights, dX, dh
//   gemm_tn  C(M,N) = A(K,M)^T * B(K,N)      weight gradients, K = T*B rows of a sequence
//   gemm_nt  C(M,N) = A(M,K)   * B(N,K)^T    (the direct NT form; nn::Gemm runs gemm_nt_dot below,
//                                            or transpose + NN for many rows)
// Every matrix has an element offset and a leading dimension, so one time step of a sequence
// buffer, or one half of a concatenated output, is addressed without sub-buffers. bias (N) is
// added to every row when has_bias != 0. When beta == 0, C is not read (it may be uninitialised).
//
// Work decomposition (CPU first, DESIGN.md "Kernel design"): work-item (ng, mg) computes a
// register tile of GEMM_TM rows x 32 columns, m = mg*GEMM_TM .., n = ng*32 .., in one of two
// forms that the host picks by the device's SIMD width or the tuning (Context::wide_tile, which
// sets GEMM_TM through nn::Gemm::rows_per_item):
//   GEMM_TM 8 (wide vectors, AVX-512): one pass over 8 rows x 32 columns, 2 x 8 float16
//     accumulators, per k two float16 of B, 8 broadcasts of A and 16 16-wide FMAs. A float16 is
//     one of 32 zmm registers, so the 16 accumulators stay in registers.
//   GEMM_TM 6 (otherwise: AVX2, GPUs): two passes over 6 rows x 16 columns, 6 float16
//     accumulators, per k one float16 of B, 6 broadcasts and 6 FMAs. On AVX2 a float16 is two
//     of 16 ymm registers: 12 accumulators + 2 of B + 1 broadcast. The 8 x 32 pass there held
//     32 accumulators, LLVM kept about 22 of them on the stack with a load and a store beside
//     most FMAs, and it ran at about half the speed (medians of three alternating runs on a
//     Zen 3, 2 cores, 256x1024x512 / 6400x1024x256 / the weight gradient 1024x256x6400: one
//     pass of 8 x 32 4.57 / 52.9 / 56.1 ms, passes of 4 x 16 2.16 / 22.8 / 35.2, of 8 x 16
//     (still 19 registers) 3.03 / 34.1 / 39.0; then 4 x 16 against 6 x 16, three more:
//     1.92 / 22.9 / 35.3 against 2.07 / 21.8 / 28.8).
// Explicit vectors, because PoCL's work-item-loop vectoriser reached about 19 GFLOP/s on the
// one-column-per-work-item form; one float16 per row about 70, two about 90, and two held in
// named registers 150-240 (AVX-512, 64x1024x256 to 6400x1024x256, 2 cores): LLVM keeps arrays
// of accumulators in memory. Column tails and NT (B strided along n) use the same tile with B
// gathered lane by lane. No local memory, no barriers. Rows past M read row M-1 and columns past
// N read column N-1 (always in bounds); neither is stored.

#ifndef GEMM_TM
#define GEMM_TM 6
#endif
#define GEMM_TN 32
#if GEMM_TM != 8 && GEMM_TM != 6
#error "gemm_tile has named accumulators for 8 rows (one pass) or 6 (two passes): GEMM_TM must be 8 or 6"
#endif

// Pieces both tile forms use. GEMM_A_ROW(r): the pointer a<r> to row m0 + r of op(A), rows past
// M clamped to M - 1. GEMM_COLS16(s, n): the offsets j<s>0 .. j<s>15 in a row of B of the 16
// columns n .., columns past N clamped to N - 1 (nl); GEMM_GATHER16(bk, s) loads them from row
// bk into one float16.
#define GEMM_A_ROW(r) __global const float* a##r = A + min(m0 + (r), M - 1) * a_ms;
#define GEMM_COL(s, i, n) const int j##s##i = min((n) + i, nl) * b_ns;
#define GEMM_COLS16(s, n)                                                                   \
  GEMM_COL(s, 0, n) GEMM_COL(s, 1, n) GEMM_COL(s, 2, n) GEMM_COL(s, 3, n) GEMM_COL(s, 4, n) \
  GEMM_COL(s, 5, n) GEMM_COL(s, 6, n) GEMM_COL(s, 7, n) GEMM_COL(s, 8, n) GEMM_COL(s, 9, n) \
  GEMM_COL(s, 10, n) GEMM_COL(s, 11, n) GEMM_COL(s, 12, n) GEMM_COL(s, 13, n)               \
  GEMM_COL(s, 14, n) GEMM_COL(s, 15, n)
#define GEMM_GATHER16(bk, s)                                                               \
  (float16)(bk[j##s##0], bk[j##s##1], bk[j##s##2], bk[j##s##3], bk[j##s##4], bk[j##s##5], \
            bk[j##s##6], bk[j##s##7], bk[j##s##8], bk[j##s##9], bk[j##s##10], bk[j##s##11], \
            bk[j##s##12], bk[j##s##13], bk[j##s##14], bk[j##s##15])

// The body the three forms share: op(A)(m, k) = A[m * a_ms + k * a_ks] and
// op(B)(k, n) = B[k * b_ks + n * b_ns]. Each kernel passes its strides with a literal 1 where
// memory is contiguous, so after inlining the compiler sees unit strides and folds the
// b_ns == 1 test.
#if GEMM_TM == 8
inline void gemm_tile(const int M, const int N, const int K, const float alpha,
                      __global const float* A, const int a_ms, const int a_ks,
                      __global const float* B, const int b_ks, const int b_ns, const float beta,
                      __global float* C, const int ldc, __global const float* bias,
                      const int has_bias) {
  const int n0 = get_global_id(0) * GEMM_TN;
  const int m0 = get_global_id(1) * GEMM_TM;
  if (n0 >= N || m0 >= M) return;
  // The 16 accumulators are named variables, not an array: LLVM then keeps them in registers.
  // With float16 acc[8] arrays the same tile ran at 84-100 GFLOP/s, with named ones at 149-238
  // (bench: gemm_nn, 2 cores).
  float16 c00 = 0.0f, c01 = 0.0f, c02 = 0.0f, c03 = 0.0f, c04 = 0.0f, c05 = 0.0f, c06 = 0.0f, c07 = 0.0f;
  float16 c10 = 0.0f, c11 = 0.0f, c12 = 0.0f, c13 = 0.0f, c14 = 0.0f, c15 = 0.0f, c16 = 0.0f, c17 = 0.0f;
  GEMM_A_ROW(0) GEMM_A_ROW(1) GEMM_A_ROW(2) GEMM_A_ROW(3)
  GEMM_A_ROW(4) GEMM_A_ROW(5) GEMM_A_ROW(6) GEMM_A_ROW(7)
#define GEMM_ROW(r)                        \
  {                                        \
    const float16 a = (float16)(a##r[ka]); \
    c0##r = GESTURECL_FMA(a, b0, c0##r);   \
    c1##r = GESTURECL_FMA(a, b1, c1##r);   \
  }
#define GEMM_ROWS \
  GEMM_ROW(0) GEMM_ROW(1) GEMM_ROW(2) GEMM_ROW(3) GEMM_ROW(4) GEMM_ROW(5) GEMM_ROW(6) GEMM_ROW(7)

  const int full = n0 + GEMM_TN <= N;
  if (b_ns == 1 && full) {
    for (int k = 0; k < K; ++k) {
      const float16 b0 = vload16(0, B + k * b_ks + n0);
      const float16 b1 = vload16(0, B + k * b_ks + n0 + 16);
      const int ka = k * a_ks;
      GEMM_ROWS
    }
  } else {
    // Column tails, and B strided along n (NT): the same tile with B gathered a lane at a time,
    // columns past N clamped to N - 1 (in bounds, never stored). One loop over k with nothing
    // nested in it, like the path above: llvmpipe ends a work-item's loops after 65,535
    // iterations in all (tests/drivers/llvmpipe_loop_limit), which the former column-by-column
    // loop (32 columns x K x 8 rows) passed at K of about 200.
    const int nl = N - 1;
    GEMM_COLS16(lo, n0) GEMM_COLS16(hi, n0 + 16)
    for (int k = 0; k < K; ++k) {
      __global const float* bk = B + k * b_ks;
      const float16 b0 = GEMM_GATHER16(bk, lo), b1 = GEMM_GATHER16(bk, hi);
      const int ka = k * a_ks;
      GEMM_ROWS
    }
  }
#undef GEMM_ROWS
#undef GEMM_ROW

  const float16 acc0[8] = {c00, c01, c02, c03, c04, c05, c06, c07};
  const float16 acc1[8] = {c10, c11, c12, c13, c14, c15, c16, c17};
  const int n_count = min(GEMM_TN, N - n0);
  for (int r = 0; r < GEMM_TM; ++r) {
    const int m = m0 + r;
    if (m >= M) break;
    __global float* c_row = C + m * ldc + n0;
    if (full) {
      float16 v0 = alpha * acc0[r], v1 = alpha * acc1[r];
      if (has_bias) {
        v0 += vload16(0, bias + n0);
        v1 += vload16(0, bias + n0 + 16);
      }
      if (beta != 0.0f) {
        v0 += beta * vload16(0, c_row);
        v1 += beta * vload16(0, c_row + 16);
      }
      vstore16(v0, 0, c_row);
      vstore16(v1, 0, c_row + 16);
    } else {
      float t[GEMM_TN];
      vstore16(acc0[r], 0, t);
      vstore16(acc1[r], 0, t + 16);
      for (int j = 0; j < n_count; ++j) {
        float c = alpha * t[j];
        if (has_bias) c += bias[n0 + j];
        if (beta != 0.0f) c += beta * c_row[j];
        c_row[j] = c;
      }
    }
  }
}

#else  // GEMM_TM == 6
inline void gemm_tile(const int M, const int N, const int K, const float alpha,
                      __global const float* A, const int a_ms, const int a_ks,
                      __global const float* B, const int b_ks, const int b_ns, const float beta,
                      __global float* C, const int ldc, __global const float* bias,
                      const int has_bias) {
  const int n0 = get_global_id(0) * GEMM_TN;
  const int m0 = get_global_id(1) * GEMM_TM;
  if (n0 >= N || m0 >= M) return;
  GEMM_A_ROW(0) GEMM_A_ROW(1) GEMM_A_ROW(2) GEMM_A_ROW(3) GEMM_A_ROW(4) GEMM_A_ROW(5)
#define GEMM_ROW(r)                        \
  {                                        \
    const float16 a = (float16)(a##r[ka]); \
    c##r = GESTURECL_FMA(a, b, c##r);      \
  }
#define GEMM_ROWS GEMM_ROW(0) GEMM_ROW(1) GEMM_ROW(2) GEMM_ROW(3) GEMM_ROW(4) GEMM_ROW(5)

  for (int h = 0; h < 2; ++h) {  // the two passes, columns n0 + 16h ..
    const int nh = n0 + 16 * h;
    if (nh >= N) break;
    float16 c0 = 0.0f, c1 = 0.0f, c2 = 0.0f, c3 = 0.0f, c4 = 0.0f, c5 = 0.0f;
    const int full = nh + 16 <= N;
    if (b_ns == 1 && full) {
      for (int k = 0; k < K; ++k) {
        const float16 b = vload16(0, B + k * b_ks + nh);
        const int ka = k * a_ks;
        GEMM_ROWS
      }
    } else {
      // Column tails, and B strided along n (NT): B gathered a lane at a time, columns past N
      // clamped to N - 1 (in bounds, never stored). One loop over k with nothing nested in it:
      // llvmpipe ends a work-item's loops after 65,535 iterations in all
      // (tests/drivers/llvmpipe_loop_limit), which two passes over K pass up to K of 32,767
      // (run() blocks K by at most 512).
      const int nl = N - 1;
      GEMM_COLS16(lo, nh)
      for (int k = 0; k < K; ++k) {
        __global const float* bk = B + k * b_ks;
        const float16 b = GEMM_GATHER16(bk, lo);
        const int ka = k * a_ks;
        GEMM_ROWS
      }
    }
    const float16 acc[GEMM_TM] = {c0, c1, c2, c3, c4, c5};
    const int n_count = min(16, N - nh);
    for (int r = 0; r < GEMM_TM; ++r) {
      const int m = m0 + r;
      if (m >= M) break;
      __global float* c_row = C + m * ldc + nh;
      if (full) {
        float16 v = alpha * acc[r];
        if (has_bias) v += vload16(0, bias + nh);
        if (beta != 0.0f) v += beta * vload16(0, c_row);
        vstore16(v, 0, c_row);
      } else {
        float t[16];
        vstore16(acc[r], 0, t);
        for (int j = 0; j < n_count; ++j) {
          float c = alpha * t[j];
          if (has_bias) c += bias[nh + j];
          if (beta != 0.0f) c += beta * c_row[j];
          c_row[j] = c;
        }
      }
    }
  }
#undef GEMM_ROWS
#undef GEMM_ROW
}
#endif
#undef GEMM_GATHER16
#undef GEMM_COLS16
#undef GEMM_COL
#undef GEMM_A_ROW

#define GEMM_ARGS                                                                          \
  const int M, const int N, const int K, const float alpha, __global const float* A,       \
      const int a_off, const int lda, __global const float* B, const int b_off,           \
      const int ldb, const float beta, __global float* C, const int c_off, const int ldc, \
      __global const float* bias, const int has_bias

__kernel void gemm_nn(GEMM_ARGS) {
  gemm_tile(M, N, K, alpha, A + a_off, lda, 1, B + b_off, ldb, 1, beta, C + c_off, ldc, bias,
            has_bias);
}

// B packed into column panels (gemm_pack_panels): panel p holds columns [32p, 32p + 32) of
// the (K_total, N) matrix, row after row, so the work-item of column tile p streams one
// contiguous strip instead of 32 floats from rows N floats apart. ldb is the panel's height
// K_total and b_off the first row of this K block times 32. N % 32 == 0 (whole tiles only).
__kernel void gemm_nn_panels(GEMM_ARGS) {
  const int p = get_global_id(0);  // this work-item's column tile and panel
  // gemm_tile reads B[k * 32 + n0] with n0 = 32p: point it n0 before panel p.
  gemm_tile(M, N, K, alpha, A + a_off, lda, 1, B + b_off + p * ldb * GEMM_TN - p * GEMM_TN,
            GEMM_TN, 1, beta, C + c_off, ldc, bias, has_bias);
}

// Bp = the (K, N) matrix B (element offset b_off, row stride ldb) as N / 32 column panels of
// (K, 32), for gemm_nn_panels. Work-item (h, p, k): half h of panel p's row k, sixteen floats.
// (A range without divisions: oclgrind's uninitialised-value check stops at the `freeze` LLVM
// makes of a paired / and %.)
__kernel void gemm_pack_panels(__global float* Bp, __global const float* B, const int b_off,
                               const int ldb, const int K, const int N) {
  const int h = get_global_id(0), p = get_global_id(1), k = get_global_id(2);
  if (p * GEMM_TN >= N || k >= K) return;
  vstore16(vload16(0, B + b_off + k * ldb + p * GEMM_TN + h * 16), 0,
           Bp + p * K * GEMM_TN + k * GEMM_TN + h * 16);
}

__kernel void gemm_tn(GEMM_ARGS) {
  gemm_tile(M, N, K, alpha, A + a_off, 1, lda, B + b_off, ldb, 1, beta, C + c_off, ldc, bias,
            has_bias);
}

__kernel void gemm_nt(GEMM_ARGS) {
  gemm_tile(M, N, K, alpha, A + a_off, lda, 1, B + b_off, 1, ldb, beta, C + c_off, ldc, bias,
            has_bias);
}

// gemm_nt_dot: C(M,N) = alpha * A(M,K) * B(N,K)^T + beta * C + bias, with both operands read
// along k, where they are contiguous: work-item (mg, ng) holds 4 rows of A x 4 rows of B as 16
// float16 partial dot products (named registers), k in steps of 16 (4 + 4 vload16, 16 FMAs),
// the last K % 16 values in scalars; the lanes are summed at the end. Rows past M read row
// M-1 and rows of B past N read row N-1 (in bounds, never stored). Work-items of one
// work-group run down the rows of A with the same 4 rows of B, so those stay in the cache. One
// loop over k and one over its tail (llvmpipe's 65,535-iteration budget: K up to about 1 M).
// It replaces NT's transpose + NN: at 32 x 6300 x 1500 (minibatch discrimination's dx shape)
// the transpose of B alone took most of the time.
// The sum of a float16's lanes. A macro, not a function: oclgrind 21.10's uninitialised-value
// check crashes (a segfault in Uninitialized::instructionExecuted) on a call that passes a
// float16 by value.
#define GEMM_HSUM(v)                                                                     \
  ((((v).s0 + (v).s1) + ((v).s2 + (v).s3)) + (((v).s4 + (v).s5) + ((v).s6 + (v).s7)) + \
   (((v).s8 + (v).s9) + ((v).sa + (v).sb)) + (((v).sc + (v).sd) + ((v).se + (v).sf)))

__kernel void gemm_nt_dot(GEMM_ARGS) {
  const int m0 = get_global_id(0) * 4;
  const int n0 = get_global_id(1) * 4;
  if (m0 >= M || n0 >= N) return;
  __global const float* a0 = A + a_off + min(m0 + 0, M - 1) * lda;
  __global const float* a1 = A + a_off + min(m0 + 1, M - 1) * lda;
  __global const float* a2 = A + a_off + min(m0 + 2, M - 1) * lda;
  __global const float* a3 = A + a_off + min(m0 + 3, M - 1) * lda;
  __global const float* b0 = B + b_off + min(n0 + 0, N - 1) * ldb;
  __global const float* b1 = B + b_off + min(n0 + 1, N - 1) * ldb;
  __global const float* b2 = B + b_off + min(n0 + 2, N - 1) * ldb;
  __global const float* b3 = B + b_off + min(n0 + 3, N - 1) * ldb;
  float16 c00 = 0.0f, c01 = 0.0f, c02 = 0.0f, c03 = 0.0f;
  float16 c10 = 0.0f, c11 = 0.0f, c12 = 0.0f, c13 = 0.0f;
  float16 c20 = 0.0f, c21 = 0.0f, c22 = 0.0f, c23 = 0.0f;
  float16 c30 = 0.0f, c31 = 0.0f, c32 = 0.0f, c33 = 0.0f;
  const int K16 = K & ~15;
  for (int k = 0; k < K16; k += 16) {
    const float16 x0 = vload16(0, a0 + k), x1 = vload16(0, a1 + k), x2 = vload16(0, a2 + k),
                  x3 = vload16(0, a3 + k);
    const float16 y0 = vload16(0, b0 + k), y1 = vload16(0, b1 + k), y2 = vload16(0, b2 + k),
                  y3 = vload16(0, b3 + k);
    c00 = GESTURECL_FMA(x0, y0, c00); c01 = GESTURECL_FMA(x0, y1, c01);
    c02 = GESTURECL_FMA(x0, y2, c02); c03 = GESTURECL_FMA(x0, y3, c03);
    c10 = GESTURECL_FMA(x1, y0, c10); c11 = GESTURECL_FMA(x1, y1, c11);
    c12 = GESTURECL_FMA(x1, y2, c12); c13 = GESTURECL_FMA(x1, y3, c13);
    c20 = GESTURECL_FMA(x2, y0, c20); c21 = GESTURECL_FMA(x2, y1, c21);
    c22 = GESTURECL_FMA(x2, y2, c22); c23 = GESTURECL_FMA(x2, y3, c23);
    c30 = GESTURECL_FMA(x3, y0, c30); c31 = GESTURECL_FMA(x3, y1, c31);
    c32 = GESTURECL_FMA(x3, y2, c32); c33 = GESTURECL_FMA(x3, y3, c33);
  }
  float4 t0 = 0.0f, t1 = 0.0f, t2 = 0.0f, t3 = 0.0f;  // row r of A x the 4 rows of B, k >= K16
  for (int k = K16; k < K; ++k) {
    const float4 y = (float4)(b0[k], b1[k], b2[k], b3[k]);
    t0 = GESTURECL_FMA((float4)(a0[k]), y, t0);
    t1 = GESTURECL_FMA((float4)(a1[k]), y, t1);
    t2 = GESTURECL_FMA((float4)(a2[k]), y, t2);
    t3 = GESTURECL_FMA((float4)(a3[k]), y, t3);
  }
  const float4 r0 = (float4)(GEMM_HSUM(c00), GEMM_HSUM(c01), GEMM_HSUM(c02), GEMM_HSUM(c03)) + t0;
  const float4 r1 = (float4)(GEMM_HSUM(c10), GEMM_HSUM(c11), GEMM_HSUM(c12), GEMM_HSUM(c13)) + t1;
  const float4 r2 = (float4)(GEMM_HSUM(c20), GEMM_HSUM(c21), GEMM_HSUM(c22), GEMM_HSUM(c23)) + t2;
  const float4 r3 = (float4)(GEMM_HSUM(c30), GEMM_HSUM(c31), GEMM_HSUM(c32), GEMM_HSUM(c33)) + t3;
  const float4 rows[4] = {r0, r1, r2, r3};
  const int n_count = min(4, N - n0);
  for (int r = 0; r < 4; ++r) {
    const int m = m0 + r;
    if (m >= M) break;
    __global float* c_row = C + c_off + m * ldc + n0;
    float v[4];
    vstore4(rows[r], 0, v);
    for (int j = 0; j < n_count; ++j) {
      float c = alpha * v[j];
      if (has_bias) c += bias[n0 + j];
      if (beta != 0.0f) c += beta * c_row[j];
      c_row[j] = c;
    }
  }
}
