// gemm_simt.cl: the SIMT shape of gemm.cl's products, for devices that run work-items as lanes
// of a wide SIMD unit (GPUs, and CPU drivers such as Mesa's llvmpipe that map work-items onto
// vector lanes; Context::kernel_family picks it). The same three forms and arguments as
// gemm.cl: C = alpha * op(A) * op(B) + beta * C + bias, row-major, element offsets and leading
// dimensions, bias (N) added when has_bias != 0, C not read when beta == 0.
//
// Work decomposition: a work-group of (wx, wy) work-items, each at most GEMM_SIMT_WG, computes a
// tile of (wy * GEMM_SIMT_WPT) rows x (wx * GEMM_SIMT_WPT) columns of C; work-item (lx, ly)
// its GEMM_SIMT_WPT x GEMM_SIMT_WPT outputs at rows ly + i wy and columns lx + j wx, so that
// neighbouring lanes (local dimension 0) read neighbouring elements of op(B) and write
// neighbouring elements of C, while a row of lanes shares each element of op(A).
//   GEMM_SIMT_LOCAL 1 (local memory on chip, CL_LOCAL: GPUs): the classic local-memory tiling
//     (as CLBlast's Xgemm and Nugteren's tutorial kernels). Per step of GEMM_SIMT_TK along k
//     the work-group stages the tile's slices of op(A) and op(B) in local memory, each
//     operand loaded with lanes along whichever of its strides is the unit one, then after a
//     barrier each work-item multiplies its outputs out of local memory.
//   GEMM_SIMT_LOCAL 0 (local memory in global memory: llvmpipe): each work-item reads its
//     operands directly; the two barriers a slice bought nothing a cache does not give there.
// The local size is read at run time, so a driver or $GESTURECL_MAX_WORK_GROUP_SIZE that allows
// fewer work-items gets a smaller tile, not a wrong one; the host sizes the grid from the local
// size it launches with (nn::Gemm). Elements outside op(A) or op(B) are staged as 0 (direct:
// rows and columns past the end read the last one) and outputs outside C are not stored; every
// work-item reaches every barrier.

#ifndef GEMM_SIMT_WG
#define GEMM_SIMT_WG 16  // work-items per work-group dimension, at most
#endif
#ifndef GEMM_SIMT_WPT
#define GEMM_SIMT_WPT 4  // outputs per work-item along each dimension
#endif
#ifndef GEMM_SIMT_TK
#define GEMM_SIMT_TK 16  // the k depth of a staged slice
#endif
#define GEMM_SIMT_TILE (GEMM_SIMT_WG * GEMM_SIMT_WPT)
#ifndef GEMM_SIMT_LOCAL
#define GEMM_SIMT_LOCAL 1  // 0: no staging, each work-item reads its operands from global memory
#endif
// The staged slices, declared by each kernel (local arrays live in kernel scope): As, op(A)'s
// (TK, tile rows), row kk at kk * GEMM_SIMT_LDA, padded by one so that a column written by
// consecutive lanes (NN: consecutive kk) falls in different banks; Bs, op(B)'s (TK, tile columns).
#define GEMM_SIMT_LDA (GEMM_SIMT_TILE + 1)

inline void gemm_simt_tile(const int M, const int N, const int K, const float alpha,
                           __global const float* A, const int a_ms, const int a_ks,
                           __global const float* B, const int b_ks, const int b_ns, const float beta,
                           __global float* C, const int ldc, __global const float* bias,
                           const int has_bias, __local float* As, __local float* Bs) {
  const int wx = get_local_size(0), wy = get_local_size(1);
  const int lx = get_local_id(0), ly = get_local_id(1);
  const int tile_m = wy * GEMM_SIMT_WPT, tile_n = wx * GEMM_SIMT_WPT;
  const int m0 = get_group_id(1) * tile_m, n0 = get_group_id(0) * tile_n;
  float acc[GEMM_SIMT_WPT][GEMM_SIMT_WPT];
#pragma unroll
  for (int i = 0; i < GEMM_SIMT_WPT; ++i) {
#pragma unroll
    for (int j = 0; j < GEMM_SIMT_WPT; ++j) acc[i][j] = 0.0f;
  }
#if GEMM_SIMT_LOCAL
  for (int k0 = 0; k0 < K; k0 += GEMM_SIMT_TK) {
    // Stage op(A)(m0 .. m0 + tile_m, k0 .. k0 + TK), lanes (lx) along k where A is contiguous
    // in k (NN, NT), along m where it is contiguous in m (TN). Strided loops over the local ids,
    // no division: oclgrind cannot check the `freeze` LLVM makes of a paired / and %.
    if (a_ks == 1) {
      for (int r = ly; r < tile_m; r += wy) {
        for (int kk = lx; kk < GEMM_SIMT_TK; kk += wx) {
          const int m = m0 + r, k = k0 + kk;
          As[kk * GEMM_SIMT_LDA + r] = m < M && k < K ? A[m * a_ms + k] : 0.0f;
        }
      }
    } else {
      for (int kk = ly; kk < GEMM_SIMT_TK; kk += wy) {
        for (int r = lx; r < tile_m; r += wx) {
          const int m = m0 + r, k = k0 + kk;
          As[kk * GEMM_SIMT_LDA + r] = m < M && k < K ? A[m * a_ms + k * a_ks] : 0.0f;
        }
      }
    }
    // Stage op(B)(k0 .. k0 + TK, n0 .. n0 + tile_n), lanes along n where B is contiguous in n
    // (NN, TN), along k where it is contiguous in k (NT).
    if (b_ns == 1) {
      for (int kk = ly; kk < GEMM_SIMT_TK; kk += wy) {
        for (int c = lx; c < tile_n; c += wx) {
          const int n = n0 + c, k = k0 + kk;
          Bs[kk * GEMM_SIMT_TILE + c] = n < N && k < K ? B[k * b_ks + n] : 0.0f;
        }
      }
    } else {
      for (int c = ly; c < tile_n; c += wy) {
        for (int kk = lx; kk < GEMM_SIMT_TK; kk += wx) {
          const int n = n0 + c, k = k0 + kk;
          Bs[kk * GEMM_SIMT_TILE + c] = n < N && k < K ? B[k * b_ks + n * b_ns] : 0.0f;
        }
      }
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    for (int kk = 0; kk < GEMM_SIMT_TK; ++kk) {
      float a[GEMM_SIMT_WPT], b[GEMM_SIMT_WPT];
#pragma unroll
      for (int i = 0; i < GEMM_SIMT_WPT; ++i) a[i] = As[kk * GEMM_SIMT_LDA + ly + i * wy];
#pragma unroll
      for (int j = 0; j < GEMM_SIMT_WPT; ++j) b[j] = Bs[kk * GEMM_SIMT_TILE + lx + j * wx];
#pragma unroll
      for (int i = 0; i < GEMM_SIMT_WPT; ++i) {
#pragma unroll
        for (int j = 0; j < GEMM_SIMT_WPT; ++j) acc[i][j] = GESTURECL_FMA(a[i], b[j], acc[i][j]);
      }
    }
    barrier(CLK_LOCAL_MEM_FENCE);  // the slices are overwritten next
  }
#else
  (void)As;  // the kernels declare the slices in both forms; only the staged one uses them
  (void)Bs;
  int ra[GEMM_SIMT_WPT], cb[GEMM_SIMT_WPT];
#pragma unroll
  for (int i = 0; i < GEMM_SIMT_WPT; ++i) {
    ra[i] = min(m0 + ly + i * wy, M - 1) * a_ms;
    cb[i] = min(n0 + lx + i * wx, N - 1) * b_ns;
  }
  for (int k = 0; k < K; ++k) {
    float a[GEMM_SIMT_WPT], b[GEMM_SIMT_WPT];
#pragma unroll
    for (int i = 0; i < GEMM_SIMT_WPT; ++i) a[i] = A[ra[i] + k * a_ks];
#pragma unroll
    for (int j = 0; j < GEMM_SIMT_WPT; ++j) b[j] = B[k * b_ks + cb[j]];
#pragma unroll
    for (int i = 0; i < GEMM_SIMT_WPT; ++i) {
#pragma unroll
      for (int j = 0; j < GEMM_SIMT_WPT; ++j) acc[i][j] = GESTURECL_FMA(a[i], b[j], acc[i][j]);
    }
  }
#endif
#pragma unroll
  for (int i = 0; i < GEMM_SIMT_WPT; ++i) {
    const int m = m0 + ly + i * wy;
    if (m >= M) continue;
#pragma unroll
    for (int j = 0; j < GEMM_SIMT_WPT; ++j) {
      const int n = n0 + lx + j * wx;
      if (n >= N) continue;
      float v = alpha * acc[i][j];
      if (beta != 0.0f) v += beta * C[m * ldc + n];
      if (has_bias) v += bias[n];
      C[m * ldc + n] = v;
    }
  }
}

#define GEMM_SIMT_ARGS                                                                     \
  const int M, const int N, const int K, const float alpha, __global const float* A,       \
      const int a_off, const int lda, __global const float* B, const int b_off,           \
      const int ldb, const float beta, __global float* C, const int c_off, const int ldc, \
      __global const float* bias, const int has_bias

// C(M,N) = A(M,K) B(K,N)
__kernel void gemm_simt_nn(GEMM_SIMT_ARGS) {
  __local float As[GEMM_SIMT_TK * GEMM_SIMT_LDA], Bs[GEMM_SIMT_TK * GEMM_SIMT_TILE];
  gemm_simt_tile(M, N, K, alpha, A + a_off, lda, 1, B + b_off, ldb, 1, beta, C + c_off, ldc, bias, has_bias, As, Bs);
}

// C(M,N) = A(K,M)^T B(K,N)
__kernel void gemm_simt_tn(GEMM_SIMT_ARGS) {
  __local float As[GEMM_SIMT_TK * GEMM_SIMT_LDA], Bs[GEMM_SIMT_TK * GEMM_SIMT_TILE];
  gemm_simt_tile(M, N, K, alpha, A + a_off, 1, lda, B + b_off, ldb, 1, beta, C + c_off, ldc, bias, has_bias, As, Bs);
}

// C(M,N) = A(M,K) B(N,K)^T
__kernel void gemm_simt_nt(GEMM_SIMT_ARGS) {
  __local float As[GEMM_SIMT_TK * GEMM_SIMT_LDA], Bs[GEMM_SIMT_TK * GEMM_SIMT_TILE];
  gemm_simt_tile(M, N, K, alpha, A + a_off, lda, 1, B + b_off, 1, ldb, beta, C + c_off, ldc, bias, has_bias, As, Bs);
}
#undef GEMM_SIMT_ARGS
