// gemm.cl: C = alpha * op(A) * op(B) + beta * C + bias, row-major, in the three forms the layers
// need:
//   gemm_nn  C(M,N) = A(M,K)   * B(K,N)      input projections with transposed weights, dX, dh
//   gemm_tn  C(M,N) = A(K,M)^T * B(K,N)      weight gradients, K = T*B rows of a sequence
//   gemm_nt  C(M,N) = A(M,K)   * B(N,K)^T    dX of minibatch discrimination
// Every matrix has an element offset and a leading dimension, so one time step of a sequence
// buffer, or one half of a concatenated output, is addressed without sub-buffers. bias (N) is
// added to every row when has_bias != 0. When beta == 0, C is not read (it may be uninitialised).
//
// Work decomposition (CPU first, DESIGN.md "Kernel design"): work-item (n, mb) computes the
// GEMM_TM rows m = mb*GEMM_TM .. +GEMM_TM-1 of column n. Consecutive work-items of dimension 0
// are consecutive columns, so PoCL's work-item-loop vectoriser turns the B loads into vector
// loads and the A loads into broadcasts: GEMM_TM vector FMAs per vector load. No local memory,
// no barriers. Rows past M read row M-1 (always in bounds) and are not stored.

#ifndef GEMM_TM
#define GEMM_TM 8
#endif

// The body the three forms share: op(A)(m, k) = A[m * a_ms + k * a_ks] and
// op(B)(k, n) = B[k * b_ks + n * b_ns]. Each kernel passes its strides as expressions with a
// literal 1 where memory is contiguous, so after inlining the compiler sees unit strides.
inline void gemm_tile(const int M, const int N, const int K, const float alpha,
                      __global const float* A, const int a_ms, const int a_ks,
                      __global const float* B, const int b_ks, const int b_ns, const float beta,
                      __global float* C, const int ldc, __global const float* bias,
                      const int has_bias) {
  const int n = get_global_id(0);
  const int m0 = get_global_id(1) * GEMM_TM;
  if (n >= N || m0 >= M) return;
  int a_row[GEMM_TM];
  float acc[GEMM_TM];
  for (int r = 0; r < GEMM_TM; ++r) {
    a_row[r] = min(m0 + r, M - 1) * a_ms;
    acc[r] = 0.0f;
  }
  __global const float* b_col = B + n * b_ns;
  for (int k = 0; k < K; ++k) {
    const float b = b_col[k * b_ks];
    for (int r = 0; r < GEMM_TM; ++r) acc[r] = fma(A[a_row[r] + k * a_ks], b, acc[r]);
  }
  for (int r = 0; r < GEMM_TM; ++r) {
    const int m = m0 + r;
    if (m < M) {
      float c = alpha * acc[r];
      if (has_bias) c += bias[n];
      if (beta != 0.0f) c += beta * C[m * ldc + n];
      C[m * ldc + n] = c;
    }
  }
}

#define GEMM_ARGS                                                                          \
  const int M, const int N, const int K, const float alpha, __global const float* A,       \
      const int a_off, const int lda, __global const float* B, const int b_off,           \
      const int ldb, const float beta, __global float* C, const int c_off, const int ldc, \
      __global const float* bias, const int has_bias

__kernel void gemm_nn(GEMM_ARGS) {
  gemm_tile(M, N, K, alpha, A + a_off, lda, 1, B + b_off, ldb, 1, beta, C + c_off, ldc, bias,
            has_bias);
}

__kernel void gemm_tn(GEMM_ARGS) {
  gemm_tile(M, N, K, alpha, A + a_off, 1, lda, B + b_off, ldb, 1, beta, C + c_off, ldc, bias,
            has_bias);
}

__kernel void gemm_nt(GEMM_ARGS) {
  gemm_tile(M, N, K, alpha, A + a_off, lda, 1, B + b_off, 1, ldb, beta, C + c_off, ldc, bias,
            has_bias);
}
