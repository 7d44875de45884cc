// GEMM on the device (kernels/gemm.cl): C = alpha * op(A) * op(B) + beta * C + bias, row-major,
// NN / TN / NT. Matrices are views into buffers (element offset + leading dimension), so a time
// step of a (T, B, F) sequence or half of a concatenated output needs no copy.
#pragma once

#include <vector>

#include "backend/kernel.hpp"
#include "backend/call_log.hpp"
#include "nn/ops/tensor_ops.hpp"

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

// The shapes of GEMM calls (run(), one entry per call however it is split) while a
// GemmCallLog lives (process-wide, one log at a time), from every Gemm whose `logged` is true.
// The recurrent layers' Gemm objects set it to false: the benchmarks' oneDNN floor of a
// training step times those products inside oneDNN's RNN primitives instead, and the others
// (dense layers, minibatch discrimination) with oneDNN's matmul.
struct GemmCall {
  GemmForm form;
  int M, N, K;
};
using GemmCallLog = CallLog<GemmCall>;

// TN runs as a transpose of the strided operand into a workspace (16 x 16 register blocks)
// followed by NN: the direct kernel reads that operand with a stride of a whole row per k.
// Measured on 2 cores: TN weight gradient 55-64 GFLOP/s direct, 96-114 transposed. NT with at
// most kNtDotMaxRows rows runs as dot products along k, where both operands are contiguous
// (gemm_nt_dot in gemm.cl), with no transpose: the transpose of B (N x K) costs as much as the
// product when M is small. More rows amortise it, and the NN tile's register blocking wins:
// NT at N = K = 1024, dot / transpose + NN in ms: M 32 0.53 / 1.45, 128 1.50 / 3.43, 256
// 4.02 / 4.75, 512 7.20 / 6.09 (N = K = 256: 0.21 / 0.22 at 256, 0.41 / 0.33 at 512).
// nt_path forces one path at any M (the tests run both; the benchmark compares them). On a
// simulator (oclgrind) Auto takes transpose + NN: oclgrind 21.10's uninitialised-value check
// crashes (a segfault inside the simulator) on gemm_nt_dot's loop; the oclgrind test
// gemm_nt_dot_oclgrind forces the dot path there with that one check off (bounds and races on). run_direct() runs the direct kernel of any form, for tests
// and benchmarks; it does not split K.
//
// On a device of the SIMT family (Context::kernel_family) every product, direct or not, runs
// as one launch of kernels/gemm_simt.cl's local-memory tiles in its own form (no transpose, no
// panels, no K blocks: the staging in local memory does what those do for the CPU shape);
// pack_panels and run_packed keep the CPU shape's kernels, which the recurrent layers' weight
// layouts use.
class Gemm {
 public:
  bool logged = true;  // recorded by a live GemmCallLog (see above)
  enum class NtPath { Auto, Dot, Transpose };
  NtPath nt_path = NtPath::Auto;
  static constexpr int kNtDotMaxRows = 256;
  explicit Gemm(Context& ctx);
  // When beta == 0, C is not read. bias (N) may be null.
  cl::Event run(GemmForm form, int M, int N, int K, float alpha, MatView A, MatView B,
                float beta, MatView C, const Buffer<float>* bias = nullptr);
  // The same with the direct kernel of each form (no transpose).
  cl::Event run_direct(GemmForm form, int M, int N, int K, float alpha, MatView A, MatView B,
                       float beta, MatView C, const Buffer<float>* bias = nullptr);
  // The transpose of the rows x cols matrix A into the workspace, as a view (cols x rows) for
  // NN products: two TN products with the same A (an LSTM's two weight gradients from one gate
  // gradient) transpose it once. Valid until the next TN or NT run() or transposed() call.
  MatView transposed(MatView A, int rows, int cols);
  // The transpose of the rows x cols matrix A written into rows [first_row, first_row + cols)
  // of the workspace that transposed() filled with a matrix of `rows` columns, keeping its
  // other rows; the view is of the whole workspace from row 0. The GRU's dHR^T is dXP^T with its
  // n rows replaced. Throws when the workspace does not hold those rows.
  MatView transposed_block(MatView A, int rows, int cols, int first_row);
  // The tile of C one work-item computes (GEMM_TM x GEMM_TN in gemm.cl): 8 x 32 in one pass
  // where the GEMM's tile is wide (AVX-512, or gemm.register_tile=wide), else 6 x 32 in two
  // passes of 16 columns (Context::wide_tile, kernels/gemm.cl).
  static int rows_per_item(const Context& ctx) { return ctx.wide_tile(Context::TileUser::Gemm) ? 8 : 6; }
  // The SIMT shape (work-group side, outputs per work-item, staging) is the context's
  // (Context::gemm_simt: GEMM_SIMT_WG, GEMM_SIMT_WPT, GEMM_SIMT_TK, GEMM_SIMT_LOCAL).
  bool simt() const { return simt_; }
  static constexpr int kColsPerItem = 32;
  // run() splits a long K into blocks whose slice of B (k_block(N) x N floats) stays in a
  // core's L2 cache (1 MiB, half of the development machine's 2 MiB), accumulating with
  // beta = 1 after the first block. Measured on 2 cores: the weight gradient 1024x256x6400
  // 85-113 -> 186-191 GFLOP/s (K blocks of 512), 256x1024x512 148-158 -> 180-213 (blocks of
  // 256). The block is clamped to [128, 512]; 128 and 1024 were slower on both shapes.
  static constexpr int kBlockFloats = 256 * 1024;
  static constexpr int kMinKBlock = 128;
  static constexpr int kMaxKBlock = 512;
  static int k_block(int N);
  // NN products (and so TN and NT through transpose + NN) with at least kPanelMinRows rows
  // and kPanelMinCols columns, N % 32 == 0, copy B into column panels first
  // (gemm_pack_panels) and run gemm_nn_panels, so that a work-item streams its 32 columns
  // contiguously instead of from rows 4N bytes apart. Measured (medians of five alternating
  // runs, 2 cores): the input projection 6400x1024x256 16.2 -> 12.5 ms; at N = 256 (weight
  // gradient 1024x256x6400, dX 6400x256x1024) no difference, so narrower B keeps its rows.
  // b_panels = false keeps the strided reads everywhere (tests run both).
  bool b_panels = true;
  static constexpr int kPanelMinRows = 128;
  static constexpr int kPanelMinCols = 512;
  // out = the (K, N) matrix B as N / 32 column panels of (K, 32), the layout gemm_nn_panels
  // reads (gemm_pack_panels; N % 32 == 0, K > 0). The LSTM's backward step reads W_hh in it too.
  void pack_panels(Buffer<float>& out, MatView B, int K, int N);
  // Whether run() copies B into panels for an NN product of this shape (b_panels and the rule
  // above), and that product from panels packed beforehand by pack_panels(): a layer that
  // multiplies by the same weight in many calls packs it once (Recurrent's input projection).
  bool packs_b(int M, int N, int K) const;
  cl::Event run_packed(int M, int N, int K, float alpha, MatView A, const Buffer<float>& panels,
                       float beta, MatView C, const Buffer<float>* bias = nullptr);

 private:
  void ensure_transposed(std::size_t n);
  cl::Event run_nn_blocked(int M, int N, int K, float alpha, MatView A, MatView B, float beta,
                           MatView C, const Buffer<float>* bias);
  // The K blocks of an NN product; B is read from panels when `panels` is not null.
  cl::Event run_k_blocks(int M, int N, int K, float alpha, MatView A, MatView B,
                         const Buffer<float>* panels, float beta, MatView C, const Buffer<float>* bias);
  // One launch of a tile kernel (gemm_nn, gemm_tn, gemm_nt or gemm_nn_panels) over C.
  cl::Event launch_tiles(Kernel& k, int M, int N, int K, float alpha, MatView A, MatView B,
                         float beta, MatView C, const Buffer<float>* bias);
  // One launch of gemm_simt.cl's kernel of `form`, its grid sized from the fitted work-group.
  cl::Event launch_simt(GemmForm form, int M, int N, int K, float alpha, MatView A, MatView B,
                        float beta, MatView C, const Buffer<float>* bias);
  Context& ctx_;
  TensorOps ops_;
  bool simt_;
  Kernel nn_, tn_, nt_, nt_dot_, nn_panels_, pack_panels_;
  Kernel simt_nn_, simt_tn_, simt_nt_;  // built on a SIMT device only
  Buffer<float> transposed_;  // workspace: A^T of a TN product, B^T of an NT product
  Buffer<float> panels_;      // workspace: B in column panels for gemm_nn_panels
};

// FLOPs of one GEMM (a multiply-add counts 2), the figure benchmarks report.
inline double gemm_flops(int M, int N, int K) { return 2.0 * M * N * K; }

}  // namespace gesturecl::nn
