// GEMM (nn/ops/gemm.hpp, kernels/gemm.cl) in its three forms against the reference, over odd sizes
// and the networks' shapes, with offsets, leading dimensions, beta and bias; its backward (the
// GEMMs of dA, dB and the bias column sums) against the reference and finite differences.
#include <gtest/gtest.h>

#include "nn/ops/gemm.hpp"
#include "nn/ops/tensor_ops.hpp"
#include "conformance/reference/gemm.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl {
namespace {

using namespace testing;
using reference::Form;

struct GemmCase {
  std::string name;
  int M, N, K;
};

std::vector<GemmCase> gemm_cases() {
  std::vector<GemmCase> cases;
  for (int m : {1, 3, 7, 33, 93, 257})
    for (int n : {1, 7, 93, 257})
      for (int k : {1, 33, 257}) {
        cases.push_back({"M" + std::to_string(m) + "_N" + std::to_string(n) + "_K" + std::to_string(k), m, n, k});
      }
  cases.push_back({"recurrent_M64_N1024_K256", 64, 1024, 256});
  cases.push_back({"projection_M256_N1024_K512", 256, 1024, 512});
  // run() splits K into blocks of Gemm::k_block(N) (512 here): two whole blocks and a tail,
  // with beta and the bias applied once.
  cases.push_back({"k_blocks_M33_N257_K1100", 33, 257, 1100});
  // Column panels (Gemm::b_panels: N % 32 == 0, N >= 512, M >= 128) with a row tail and K
  // blocks of 512 plus a tail.
  cases.push_back({"panels_M129_N512_K1100", 129, 512, 1100});
  cases.push_back({"panels_M128_N512_K9", 128, 512, 9});  // small enough for oclgrind
  return cases;
}

nn::GemmForm device_form(Form f) {
  return f == Form::NN ? nn::GemmForm::NN : f == Form::TN ? nn::GemmForm::TN : nn::GemmForm::NT;
}

// C = alpha op(A) op(B) + beta C + bias with every matrix at an offset inside a larger buffer
// and with a leading dimension wider than the matrix.
void check_gemm(Form form, const GemmCase& c, double beta, bool with_bias, bool direct = false,
                nn::Gemm::NtPath nt_path = nn::Gemm::NtPath::Auto, bool b_panels = true) {
  Context& ctx = test_context();
  const int M = c.M, N = c.N, K = c.K;
  const int a_rows = form == Form::TN ? K : M, a_cols = form == Form::TN ? M : K;
  const int b_rows = form == Form::NT ? N : K, b_cols = form == Form::NT ? K : N;
  const int lda = a_cols + 3, ldb = b_cols + 1, ldc = N + 2, off = 5;
  const auto A = random_values(size_t(off) + size_t(a_rows) * lda, 1);
  const auto B = random_values(size_t(off) + size_t(b_rows) * ldb, 2);
  auto C = random_values(size_t(off) + size_t(M) * ldc, 3);
  const auto bias = random_values(size_t(N), 4);

  GuardedBuffer a(ctx, A), b(ctx, B), cbuf(ctx, C), bias_dev(ctx, bias);
  nn::Gemm gemm(ctx);
  gemm.nt_path = nt_path;
  gemm.b_panels = b_panels;
  const auto run = direct ? &nn::Gemm::run_direct : &nn::Gemm::run;
  (gemm.*run)(device_form(form), M, N, K, 0.75f, {a.get(), off, lda}, {b.get(), off, ldb},
           static_cast<float>(beta), {cbuf.get(), off, ldc}, with_bias ? bias_dev.get() : nullptr);
  EXPECT_TRUE(cbuf.guards_intact("C"));

  // The reference on the same views: shift the offset away.
  const std::vector<double> A0(A.begin() + off, A.end()), B0(B.begin() + off, B.end());
  std::vector<double> C0(C.begin() + off, C.end());
  reference::gemm(form, M, N, K, 0.75, A0, lda, B0, ldb, beta, C0, ldc, with_bias ? &bias : nullptr);
  std::copy(C0.begin(), C0.end(), C.begin() + off);
  // Untouched padding columns keep their values, so comparing all of C checks them too.
  // K-term dot products in float: error grows like sqrt(K).
  const Tolerance tol{2e-6 * std::sqrt(double(K)) * 4, 1e-5 * std::sqrt(double(K))};
  EXPECT_TRUE(all_close("C", cbuf.download(), C, tol));
}

class GemmSweep : public ::testing::TestWithParam<GemmCase> {};
TEST_P(GemmSweep, NnForwardMatchesReference) { check_gemm(Form::NN, GetParam(), 0.0, true); }
TEST_P(GemmSweep, TnForwardMatchesReference) { check_gemm(Form::TN, GetParam(), 1.0, false); }
// run() computes NT as dot products along k (gemm_nt_dot) up to Gemm::kNtDotMaxRows rows (every
// shape of the sweep but M 257), else, or when asked, as transpose + NN; each path forced too.
TEST_P(GemmSweep, NtForwardMatchesReference) { check_gemm(Form::NT, GetParam(), 0.5, true); }
TEST_P(GemmSweep, NtDotForwardMatchesReference) {
  check_gemm(Form::NT, GetParam(), 0.5, true, false, nn::Gemm::NtPath::Dot);
}
TEST_P(GemmSweep, NtByTransposeForwardMatchesReference) {
  check_gemm(Form::NT, GetParam(), 0.5, true, false, nn::Gemm::NtPath::Transpose);
}
// Wide products run on B in column panels (gemm_nn_panels); the plain NN tile at those shapes.
TEST_P(GemmSweep, NnWithoutPanelsMatchesReference) {
  check_gemm(Form::NN, GetParam(), 0.5, true, false, nn::Gemm::NtPath::Auto, false);
}
// run() computes TN as transpose + NN; the direct kernels are checked on their own.
TEST_P(GemmSweep, DirectTnForwardMatchesReference) { check_gemm(Form::TN, GetParam(), 0.5, true, true); }
TEST_P(GemmSweep, DirectNtForwardMatchesReference) { check_gemm(Form::NT, GetParam(), 1.0, false, true); }
INSTANTIATE_TEST_SUITE_P(Shapes, GemmSweep, ::testing::ValuesIn(gemm_cases()),
                         [](const auto& info) { return info.param.name; });

// L = sum(C .* R) with C = A B + bias: dA = R B^T (NT), dB = A^T R (TN), dbias = column sums of R.
struct GemmGrads {
  std::vector<double> dA, dB, dbias;
};
GemmGrads reference_gemm_backward(int M, int N, int K, const std::vector<double>& A,
                                  const std::vector<double>& B, const std::vector<double>& R) {
  GemmGrads g{std::vector<double>(size_t(M) * K), std::vector<double>(size_t(K) * N), std::vector<double>(N, 0.0)};
  reference::gemm(Form::NT, M, K, N, 1.0, R, N, B, N, 0.0, g.dA, K);
  reference::gemm(Form::TN, K, N, M, 1.0, A, K, R, N, 0.0, g.dB, N);
  for (int m = 0; m < M; ++m)
    for (int n = 0; n < N; ++n) g.dbias[n] += R[m * N + n];
  return g;
}

TEST(Gemm, ReferenceBackwardMatchesFiniteDifferences) {
  const int M = 4, N = 3, K = 5;
  std::vector<double> A = random_values(size_t(M) * K, 1), B = random_values(size_t(K) * N, 2);
  std::vector<double> bias = random_values(N, 3);
  const auto R = random_values(size_t(M) * N, 4);
  const auto loss = [&] {
    std::vector<double> C(size_t(M) * N);
    reference::gemm(Form::NN, M, N, K, 1.0, A, K, B, N, 0.0, C, N, &bias);
    return dot(C, R);
  };
  const GemmGrads g = reference_gemm_backward(M, N, K, A, B, R);
  const Tolerance fd{1e-7, 1e-6};
  EXPECT_TRUE(all_close("dA", g.dA, finite_difference(A, loss), fd));
  EXPECT_TRUE(all_close("dB", g.dB, finite_difference(B, loss), fd));
  EXPECT_TRUE(all_close("dbias", g.dbias, finite_difference(bias, loss), fd));
}

TEST(Gemm, BackwardMatchesReference) {
  Context& ctx = test_context();
  for (const GemmCase& c : {GemmCase{"small", 7, 33, 3}, GemmCase{"projection", 257, 93, 33}}) {
    SCOPED_TRACE(c.name);
    const int M = c.M, N = c.N, K = c.K;
    const auto A = random_values(size_t(M) * K, 5), B = random_values(size_t(K) * N, 6);
    const auto R = random_values(size_t(M) * N, 7);
    GuardedBuffer a(ctx, A), b(ctx, B), r(ctx, R), dA(ctx, size_t(M) * K), dB(ctx, size_t(K) * N), db(ctx, N);
    nn::Gemm gemm(ctx);
    nn::TensorOps ops(ctx);
    gemm.run(nn::GemmForm::NT, M, K, N, 1.0f, {r.get(), 0, N}, {b.get(), 0, N}, 0.0f, {dA.get(), 0, K});
    gemm.run(nn::GemmForm::TN, K, N, M, 1.0f, {a.get(), 0, K}, {r.get(), 0, N}, 0.0f, {dB.get(), 0, N});
    ops.sum_rows(*db, *r, M, N, 0.0f);
    EXPECT_TRUE(dA.guards_intact("dA"));
    EXPECT_TRUE(dB.guards_intact("dB"));
    EXPECT_TRUE(db.guards_intact("dbias"));
    const GemmGrads g = reference_gemm_backward(M, N, K, A, B, R);
    EXPECT_TRUE(all_close("dA", dA.download(), g.dA, kFloatTolerance));
    EXPECT_TRUE(all_close("dB", dB.download(), g.dB, {1e-4, 1e-4}));  // sums of 257 terms
    EXPECT_TRUE(all_close("dbias", db.download(), g.dbias, {1e-4, 1e-4}));
  }
}

// Bias column sums: one pass under 2 x TensorOps::kSumRowsBlock rows, blocks of rows (chunks of
// 256 columns and a column tail) and a pass over the blocks' sums from there; beta and out2.
TEST(TensorOps, SumRowsMatchesReference) {
  Context& ctx = test_context();
  const int block = nn::TensorOps::kSumRowsBlock;
  for (int rows : {1, 2 * block - 1, 2 * block, 5 * block + 3})
    for (int cols : {7, 256, 300, 1030}) {
      SCOPED_TRACE(std::to_string(rows) + "x" + std::to_string(cols));
      const auto in = random_values(size_t(rows) * cols, 11);
      const auto start = random_values(size_t(cols), 12);
      GuardedBuffer src(ctx, in), out(ctx, start), out2(ctx, start);
      nn::TensorOps ops(ctx);
      ops.sum_rows(*out, *src, rows, cols, 0.5f, out2.get());
      std::vector<double> want(static_cast<size_t>(cols));
      for (int c = 0; c < cols; ++c) {
        double sum = 0.0;
        for (int r = 0; r < rows; ++r) sum += static_cast<float>(in[size_t(r) * cols + c]);
        want[c] = 0.5 * static_cast<float>(start[c]) + sum;
      }
      EXPECT_TRUE(out.guards_intact("out"));
      EXPECT_TRUE(out2.guards_intact("out2"));
      const Tolerance tol{2e-6 * std::sqrt(double(rows)) * 4, 1e-5 * std::sqrt(double(rows))};
      EXPECT_TRUE(all_close("out", out.download(), want, tol));
      EXPECT_TRUE(all_close("out2", out2.download(), want, tol));
    }
}

// fill_value: lengths below, at and past a multiple of its work-group of 64, and nothing
// written past n.
TEST(TensorOps, FillWritesExactlyN) {
  Context& ctx = test_context();
  nn::TensorOps ops(ctx);
  for (int n : {1, 63, 64, 65, 1000, 4099}) {
    SCOPED_TRACE(n);
    GuardedBuffer x(ctx, random_values(size_t(n), 5));
    ops.fill(*x, n, -2.5f);
    EXPECT_TRUE(all_close("fill", x.download(), std::vector<double>(size_t(n), -2.5), {0, 0}));
    EXPECT_TRUE(x.guards_intact("fill"));
  }
}

// Shapes with only edge blocks, one whole 16 x 16 block, whole blocks beside edges, and block
// counts that are not multiples of the 8 x 4 blocks of a work-group (200 x 300: 13 x 19 blocks).
TEST(TensorOps, TransposeAndCopyBlock) {
  for (auto [rows, cols] : std::vector<std::pair<int, int>>{{40, 33}, {1, 1}, {16, 16}, {3, 130}, {200, 300}}) {
  SCOPED_TRACE(std::to_string(rows) + "x" + std::to_string(cols));
  Context& ctx = test_context();
  const auto in = random_values(size_t(rows) * cols, 8);
  GuardedBuffer src(ctx, in), t(ctx, size_t(rows) * cols), block(ctx, size_t(rows) * (cols + 4));
  nn::TensorOps ops(ctx);
  ops.transpose(*t, *src, rows, cols);
  std::vector<double> want_t(in.size());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) want_t[c * rows + r] = in[r * cols + c];
  EXPECT_TRUE(all_close("transpose", t.download(), want_t, {0, 0}));
  block->fill(1.0f);
  ops.copy_block(*block, 2, cols + 4, *src, 0, cols, rows, cols, /*accumulate=*/true);
  std::vector<double> want_b(size_t(rows) * (cols + 4), 1.0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) want_b[r * (cols + 4) + 2 + c] += static_cast<float>(in[r * cols + c]);
  EXPECT_TRUE(all_close("copy_block", block.download(), want_b, {1e-7, 1e-7}));
  EXPECT_TRUE(t.guards_intact("transpose"));
  EXPECT_TRUE(block.guards_intact("copy_block"));
  }
}

// transpose with an output offset writes its (cols, rows) block there and nothing else; the
// GEMM's transposed_block puts a second transpose over rows of the first (the GRU's dHR^T from
// dXP^T), and refuses rows outside the workspace.
TEST(TensorOps, TransposeIntoAnOffsetKeepsTheRest) {
  Context& ctx = test_context();
  const int rows = 37, cols = 21, off = 5 * rows + 3;
  const auto in = random_values(size_t(rows) * cols, 12);
  GuardedBuffer src(ctx, in), t(ctx, size_t(off) + size_t(rows) * cols + 40);
  t->fill(-2.0f);
  nn::TensorOps(ctx).transpose(*t, *src, rows, cols, 0, 0, off);
  std::vector<double> want(size_t(off) + size_t(rows) * cols + 40, -2.0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) want[size_t(off) + size_t(c) * rows + r] = in[size_t(r) * cols + c];
  EXPECT_TRUE(all_close("transpose at an offset", t.download(), want, {0, 0}));
  EXPECT_TRUE(t.guards_intact("transpose at an offset"));
}

TEST(Gemm, TransposedBlockReplacesRowsOfTheWorkspace) {
  Context& ctx = test_context();
  const int rows = 40, cols = 24, S = 16;  // A (rows, cols); then its last cols - S columns from C
  const auto a = random_values(size_t(rows) * cols, 13), c = random_values(size_t(rows) * cols, 14);
  Buffer<float> A(ctx, to_float(a)), Cm(ctx, to_float(c));
  nn::Gemm gemm(ctx);
  gemm.transposed({&A, 0, cols}, rows, cols);
  const nn::MatView t = gemm.transposed_block({&Cm, S, cols}, rows, cols - S, S);
  EXPECT_EQ(t.ld, rows);
  std::vector<float> got = t.buffer->download();
  got.resize(size_t(rows) * cols);
  std::vector<double> want(size_t(rows) * cols);
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < cols; ++k) want[size_t(k) * rows + r] = (k < S ? a : c)[size_t(r) * cols + k];
  EXPECT_TRUE(all_close("transposed_block", got, want, {0, 0}));
  EXPECT_THROW(gemm.transposed_block({&Cm, 0, cols}, rows, cols, 1), BackendError);
}

}  // namespace
}  // namespace gesturecl
