#include "nn/ops/gemm.hpp"

#include <algorithm>

namespace gesturecl::nn {

namespace {
std::string tile_option(const Context& ctx) {
  return "-DGEMM_TM=" + std::to_string(Gemm::rows_per_item(ctx));
}
static_assert(Gemm::kColsPerItem == 32, "GEMM_TN in gemm.cl is 32");
// Local memory stages the operands by default where it is on chip (CL_LOCAL); where it is global
// memory (llvmpipe), the staging costs two barriers a slice and buys nothing the cache does not
// give: on llvmpipe the GEMM's conformance run took 2945 ms staged, 710 direct (the CPU shape
// 2082). The tuning may choose otherwise (Context::gemm_simt).
std::string simt_option(const Context& ctx) {
  const Context::GemmSimtShape& shape = ctx.gemm_simt();
  return "-DGEMM_SIMT_WG=" + std::to_string(shape.group) + " -DGEMM_SIMT_WPT=" + std::to_string(shape.outputs) +
         " -DGEMM_SIMT_TK=" + std::to_string(shape.depth) + " -DGEMM_SIMT_LOCAL=" + (shape.local ? "1" : "0");
}}

Gemm::Gemm(Context& ctx)
    : ctx_(ctx),
      ops_(ctx),
      simt_(ctx.gemm_family() == Context::KernelFamily::Simt),
      nn_(ctx, {"gemm.cl"}, "gemm_nn", tile_option(ctx)),
      tn_(ctx, {"gemm.cl"}, "gemm_tn", tile_option(ctx)),
      nt_(ctx, {"gemm.cl"}, "gemm_nt", tile_option(ctx)),
      nt_dot_(ctx, {"gemm.cl"}, "gemm_nt_dot", tile_option(ctx)),
      nn_panels_(ctx, {"gemm.cl"}, "gemm_nn_panels", tile_option(ctx)),
      pack_panels_(ctx, {"gemm.cl"}, "gemm_pack_panels", tile_option(ctx)),
      transposed_(ctx, 1), panels_(ctx, 1) {
  if (simt_) {
    simt_nn_ = Kernel(ctx, {"gemm_simt.cl"}, "gemm_simt_nn", simt_option(ctx));
    simt_tn_ = Kernel(ctx, {"gemm_simt.cl"}, "gemm_simt_tn", simt_option(ctx));
    simt_nt_ = Kernel(ctx, {"gemm_simt.cl"}, "gemm_simt_nt", simt_option(ctx));
  }
}

cl::Event Gemm::run(GemmForm form, int M, int N, int K, float alpha, MatView A, MatView B,
                    float beta, MatView C, const Buffer<float>* bias) {
  if (logged) GemmCallLog::record({form, M, N, K});
  if (simt_) return launch_simt(form, M, N, K, alpha, A, B, beta, C, bias);
  if (form == GemmForm::TN) {  // A stored (K, M) -> A^T (M, K)
    ensure_transposed(size_t(M) * K);
    ops_.transpose(transposed_, *A.buffer, K, M, A.offset, A.ld);
    return run_nn_blocked(M, N, K, alpha, {&transposed_, 0, K}, B, beta, C, bias);
  }
  const bool dot = nt_path == NtPath::Dot ||
                   (nt_path == NtPath::Auto && M <= kNtDotMaxRows && !ctx_.device().simulator);
  if (form == GemmForm::NT && dot) {
    nt_dot_.args(M, N, K, alpha, *A.buffer, A.offset, A.ld, *B.buffer, B.offset, B.ld, beta, *C.buffer, C.offset,
                 C.ld, bias, bias ? 1 : 0);
    // Work-item (row tile, column tile) of 4 x 4; a work-group runs down up to 8 row tiles with
    // the same rows of B.
    const std::size_t row_tiles = (static_cast<std::size_t>(M) + 3) / 4, col_tiles = (static_cast<std::size_t>(N) + 3) / 4;
    return nt_dot_.launch(Range(row_tiles, col_tiles), Range(std::min<std::size_t>(8, row_tiles), 1));
  }
  if (form == GemmForm::NT) {  // B stored (N, K) -> B^T (K, N)
    ensure_transposed(size_t(K) * N);
    ops_.transpose(transposed_, *B.buffer, N, K, B.offset, B.ld);
    return run_nn_blocked(M, N, K, alpha, A, {&transposed_, 0, N}, beta, C, bias);
  }
  return run_nn_blocked(M, N, K, alpha, A, B, beta, C, bias);
}

bool Gemm::packs_b(int M, int N, int K) const {
  return !simt_ && b_panels && K > 0 && N % kColsPerItem == 0 && N >= kPanelMinCols && M >= kPanelMinRows;
}

cl::Event Gemm::run_packed(int M, int N, int K, float alpha, MatView A, const Buffer<float>& panels,
                           float beta, MatView C, const Buffer<float>* bias) {
  if (logged) GemmCallLog::record({GemmForm::NN, M, N, K});
  if (N % kColsPerItem != 0 || panels.size() < size_t(K) * N) {
    throw BackendError("Gemm::run_packed: panels of " + std::to_string(panels.size()) +
                       " floats for a (" + std::to_string(K) + ", " + std::to_string(N) + ") B");
  }
  return run_k_blocks(M, N, K, alpha, A, {}, &panels, beta, C, bias);
}

cl::Event Gemm::run_nn_blocked(int M, int N, int K, float alpha, MatView A, MatView B, float beta,
                               MatView C, const Buffer<float>* bias) {
  if (!packs_b(M, N, K)) return run_k_blocks(M, N, K, alpha, A, B, nullptr, beta, C, bias);
  if (panels_.size() < size_t(K) * N) panels_ = Buffer<float>(ctx_, size_t(K) * N);
  pack_panels(panels_, B, K, N);
  return run_k_blocks(M, N, K, alpha, A, B, &panels_, beta, C, bias);
}

cl::Event Gemm::run_k_blocks(int M, int N, int K, float alpha, MatView A, MatView B,
                             const Buffer<float>* panels, float beta, MatView C, const Buffer<float>* bias) {
  // K blocks (one when K <= k_block(N)); beta and the bias with the first.
  const int kb = k_block(N);
  cl::Event e;
  int k0 = 0;
  do {
    const int kc = std::min(kb, K - k0);
    // gemm_nn_panels reads B's panels (ldb: their height K, offset: row k0 of each).
    const MatView b = panels ? MatView{panels, k0 * kColsPerItem, K}
                             : MatView{B.buffer, B.offset + k0 * B.ld, B.ld};
    e = launch_tiles(panels ? nn_panels_ : nn_, M, N, kc, alpha, {A.buffer, A.offset + k0, A.ld}, b,
                     k0 == 0 ? beta : 1.0f, C, k0 == 0 ? bias : nullptr);
    k0 += kb;
  } while (k0 < K);
  return e;
}

void Gemm::pack_panels(Buffer<float>& out, MatView B, int K, int N) {
  pack_panels_.args(out, *B.buffer, B.offset, B.ld, K, N)
      .launch(Range(2, N / kColsPerItem, K), Range(2, 1, std::min(K, 32)));
}

MatView Gemm::transposed(MatView A, int rows, int cols) {
  ensure_transposed(size_t(rows) * cols);
  ops_.transpose(transposed_, *A.buffer, rows, cols, A.offset, A.ld);
  return {&transposed_, 0, rows};
}

MatView Gemm::transposed_block(MatView A, int rows, int cols, int first_row) {
  if (transposed_.size() < size_t(first_row + cols) * rows) {
    throw BackendError("Gemm::transposed_block: rows " + std::to_string(first_row) + ".." +
                       std::to_string(first_row + cols) + " of " + std::to_string(rows) +
                       " columns are outside the workspace (" + std::to_string(transposed_.size()) +
                       " floats)");
  }
  ops_.transpose(transposed_, *A.buffer, rows, cols, A.offset, A.ld, first_row * rows);
  return {&transposed_, 0, rows};
}

int Gemm::k_block(int N) {
  return std::clamp(kBlockFloats / std::max(N, 1), kMinKBlock, kMaxKBlock);
}

void Gemm::ensure_transposed(std::size_t n) {
  if (transposed_.size() < n) transposed_ = Buffer<float>(ctx_, n);
}

cl::Event Gemm::run_direct(GemmForm form, int M, int N, int K, float alpha, MatView A, MatView B,
                           float beta, MatView C, const Buffer<float>* bias) {
  if (simt_) return launch_simt(form, M, N, K, alpha, A, B, beta, C, bias);
  return launch_tiles(form == GemmForm::NN ? nn_ : form == GemmForm::TN ? tn_ : nt_, M, N, K, alpha,
                      A, B, beta, C, bias);
}

cl::Event Gemm::launch_tiles(Kernel& k, int M, int N, int K, float alpha, MatView A, MatView B,
                             float beta, MatView C, const Buffer<float>* bias) {
  k.args(M, N, K, alpha, *A.buffer, A.offset, A.ld, *B.buffer, B.offset, B.ld, beta, *C.buffer,
         C.offset, C.ld, bias, bias ? 1 : 0);
  // One work-item per tile of rows_per_item rows x kColsPerItem columns; work-groups of 4 tiles
  // down the rows (a PoCL work-group is one task; the vectors are explicit in the kernel).
  const std::size_t col_groups = (static_cast<std::size_t>(N) + kColsPerItem - 1) / kColsPerItem;
  const std::size_t rows = static_cast<std::size_t>(rows_per_item(ctx_));
  const std::size_t row_groups = (static_cast<std::size_t>(M) + rows - 1) / rows;
  return k.launch(Range(col_groups, row_groups),
                  Range(1, std::min<std::size_t>(4, k.max_work_group_size())));
}

cl::Event Gemm::launch_simt(GemmForm form, int M, int N, int K, float alpha, MatView A, MatView B,
                            float beta, MatView C, const Buffer<float>* bias) {
  Kernel& k = form == GemmForm::NN ? simt_nn_ : form == GemmForm::TN ? simt_tn_ : simt_nt_;
  k.args(M, N, K, alpha, *A.buffer, A.offset, A.ld, *B.buffer, B.offset, B.ld, beta, *C.buffer,
         C.offset, C.ld, bias, bias ? 1 : 0);
  // The kernel reads its work-group's size: a driver that allows fewer than 16 x 16 work-items
  // gets smaller tiles, and the grid follows the work-group it will really launch with.
  const Context::GemmSimtShape& shape = ctx_.gemm_simt();
  const Range local = k.fit_local(Range(shape.group, shape.group));
  const std::size_t outputs = static_cast<std::size_t>(shape.outputs);
  const std::size_t tile_n = local.size[0] * outputs, tile_m = local.size[1] * outputs;
  const std::size_t groups_n = (static_cast<std::size_t>(N) + tile_n - 1) / tile_n;
  const std::size_t groups_m = (static_cast<std::size_t>(M) + tile_m - 1) / tile_m;
  return k.launch(Range(std::max<std::size_t>(groups_n, 1) * local.size[0], std::max<std::size_t>(groups_m, 1) * local.size[1]),
                  local);
}

}  // namespace gesturecl::nn
