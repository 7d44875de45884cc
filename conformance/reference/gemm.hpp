// Reference GEMM in double precision: C = alpha * op(A) op(B) + beta * C + bias, row-major,
// the three forms of kernels/gemm.cl. Written for clarity, not speed.
#pragma once

#include <vector>

namespace gesturecl::reference {

enum class Form { NN, TN, NT };

// A is (M, K) for NN/NT and stored (K, M) for TN; B is (K, N) for NN/TN and stored (N, K) for NT.
inline void gemm(Form form, int M, int N, int K, double alpha, const std::vector<double>& A,
                 int lda, const std::vector<double>& B, int ldb, double beta,
                 std::vector<double>& C, int ldc, const std::vector<double>* bias = nullptr) {
  for (int m = 0; m < M; ++m) {
    for (int n = 0; n < N; ++n) {
      double sum = 0.0;
      for (int k = 0; k < K; ++k) {
        const double a = form == Form::TN ? A[k * lda + m] : A[m * lda + k];
        const double b = form == Form::NT ? B[n * ldb + k] : B[k * ldb + n];
        sum += a * b;
      }
      double c = alpha * sum + (bias ? (*bias)[n] : 0.0);
      if (beta != 0.0) c += beta * C[m * ldc + n];
      C[m * ldc + n] = c;
    }
  }
}

}  // namespace gesturecl::reference
