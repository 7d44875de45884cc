// GEMM on the device (kernels/gemm.cl): C = alpha * op(A) * op(B) + beta * C + bias, row-major,
// NN / TN / NT. Matrices are views into buffers (element offset + leading dimension), so a time
// step of a (T, B, F) sequence or half of a concatenated output needs no copy.
#pragma once

#include "backend/kernel.hpp"

namespace gesturecl::nn {

// A row-major matrix inside a buffer: element (r, c) is buffer[offset + r * ld + c].
struct MatView {
  const Buffer<float>* buffer;
  int offset;
  int ld;
};

enum class GemmForm {
  NN,  // C(M,N) = A(M,K) B(K,N)
  TN,  // C(M,N) = A(K,M)^T B(K,N)
  NT,  // C(M,N) = A(M,K) B(N,K)^T
};

class Gemm {
 public:
  explicit Gemm(Context& ctx);
  // When beta == 0, C is not read. bias (N) may be null.
  cl::Event run(GemmForm form, int M, int N, int K, float alpha, MatView A, MatView B,
                float beta, MatView C, const Buffer<float>* bias = nullptr);
  // Rows of C one work-item computes (GEMM_TM in gemm.cl).
  static constexpr int kRowsPerItem = 8;

 private:
  Kernel nn_, tn_, nt_;
};

// FLOPs of one GEMM (a multiply-add counts 2), the figure benchmarks report.
inline double gemm_flops(int M, int N, int K) { return 2.0 * M * N * K; }

}  // namespace gesturecl::nn
