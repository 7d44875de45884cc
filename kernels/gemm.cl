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

#define GEMM_STORE()                                                    \
  for (int r = 0; r < GEMM_TM; ++r) {                                   \
    const int m = m0 + r;                                               \
    if (m < M) {                                                        \
      float c = alpha * acc[r];                                         \
      if (has_bias) c += bias[n];                                       \
      if (beta != 0.0f) c += beta * C[m * ldc + n];                     \
      C[m * ldc + n] = c;                                               \
    }                                                                   \
  }

__kernel void gemm_nn(const int M, const int N, const int K, const float alpha,
                      __global const float* A, const int a_off, const int lda,
                      __global const float* B, const int b_off, const int ldb, const float beta,
                      __global float* C, const int c_off, const int ldc,
                      __global const float* bias, const int has_bias) {
  const int n = get_global_id(0);
  const int m0 = get_global_id(1) * GEMM_TM;
  if (n >= N || m0 >= M) return;
  A += a_off;
  B += b_off;
  C += c_off;
  int row[GEMM_TM];
  float acc[GEMM_TM];
  for (int r = 0; r < GEMM_TM; ++r) {
    row[r] = min(m0 + r, M - 1) * lda;
    acc[r] = 0.0f;
  }
  for (int k = 0; k < K; ++k) {
    const float b = B[k * ldb + n];
    for (int r = 0; r < GEMM_TM; ++r) acc[r] = fma(A[row[r] + k], b, acc[r]);
  }
  GEMM_STORE()
}

__kernel void gemm_tn(const int M, const int N, const int K, const float alpha,
                      __global const float* A, const int a_off, const int lda,
                      __global const float* B, const int b_off, const int ldb, const float beta,
                      __global float* C, const int c_off, const int ldc,
                      __global const float* bias, const int has_bias) {
  const int n = get_global_id(0);
  const int m0 = get_global_id(1) * GEMM_TM;
  if (n >= N || m0 >= M) return;
  A += a_off;
  B += b_off;
  C += c_off;
  int col[GEMM_TM];
  float acc[GEMM_TM];
  for (int r = 0; r < GEMM_TM; ++r) {
    col[r] = min(m0 + r, M - 1);
    acc[r] = 0.0f;
  }
  for (int k = 0; k < K; ++k) {
    const float b = B[k * ldb + n];
    const int a_row = k * lda;
    for (int r = 0; r < GEMM_TM; ++r) acc[r] = fma(A[a_row + col[r]], b, acc[r]);
  }
  GEMM_STORE()
}

__kernel void gemm_nt(const int M, const int N, const int K, const float alpha,
                      __global const float* A, const int a_off, const int lda,
                      __global const float* B, const int b_off, const int ldb, const float beta,
                      __global float* C, const int c_off, const int ldc,
                      __global const float* bias, const int has_bias) {
  const int n = get_global_id(0);
  const int m0 = get_global_id(1) * GEMM_TM;
  if (n >= N || m0 >= M) return;
  A += a_off;
  B += b_off;
  C += c_off;
  int row[GEMM_TM];
  float acc[GEMM_TM];
  for (int r = 0; r < GEMM_TM; ++r) {
    row[r] = min(m0 + r, M - 1) * lda;
    acc[r] = 0.0f;
  }
  const int b_row = n * ldb;
  for (int k = 0; k < K; ++k) {
    const float b = B[b_row + k];
    for (int r = 0; r < GEMM_TM; ++r) acc[r] = fma(A[row[r] + k], b, acc[r]);
  }
  GEMM_STORE()
}
