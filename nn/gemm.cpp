#include "nn/gemm.hpp"

#include <algorithm>

namespace gesturecl::nn {

namespace {
const std::string kTileOption = "-DGEMM_TM=" + std::to_string(Gemm::kRowsPerItem);
}

Gemm::Gemm(Context& ctx)
    : nn_(ctx, {"gemm.cl"}, "gemm_nn", kTileOption),
      tn_(ctx, {"gemm.cl"}, "gemm_tn", kTileOption),
      nt_(ctx, {"gemm.cl"}, "gemm_nt", kTileOption) {}

cl::Event Gemm::run(GemmForm form, int M, int N, int K, float alpha, MatView A, MatView B,
                    float beta, MatView C, const Buffer<float>* bias) {
  Kernel& k = form == GemmForm::NN ? nn_ : form == GemmForm::TN ? tn_ : nt_;
  k.args(M, N, K, alpha, *A.buffer, A.offset, A.ld, *B.buffer, B.offset, B.ld, beta, *C.buffer,
         C.offset, C.ld, bias, bias ? 1 : 0);
  // Columns in groups of up to 64 work-items (one PoCL work-group = one vectorised loop).
  const std::size_t local = std::min<std::size_t>(
      {64, (static_cast<std::size_t>(N) + 7) / 8 * 8, k.max_work_group_size()});
  const std::size_t row_groups = (static_cast<std::size_t>(M) + kRowsPerItem - 1) / kRowsPerItem;
  return k.launch(Range(N, row_groups), Range(local, 1));
}

}  // namespace gesturecl::nn
