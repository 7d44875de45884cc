// LSTM: the reference backward against finite differences of the reference forward, and the
// device layer (nn/layers/lstm.hpp, kernels/lstm.cl) against the reference, forward and backward, over
// the shape sweep and the paper's sizes, with guard regions around every output.
#include <gtest/gtest.h>

#include <fstream>

#include "nn/layers/dense.hpp"
#include "nn/layers/lstm.hpp"
#include "conformance/reference/lstm.hpp"
#include "tests/rnn_test_util.hpp"
#include "tests/test_context.hpp"
#include "tests/test_files.hpp"
#include "tests/scoped_env.hpp"
#include "backend/kernel_source.hpp"

namespace gesturecl {
namespace {

using namespace testing;
using reference::RnnShape;

TEST(Lstm, ReferenceBackwardMatchesFiniteDifferences) {
  for (const bool reverse : {false, true}) {
    for (const bool with_dropout : {false, true}) {
      const RnnShape s{4, 2, 3, 5};
      reference::RnnParams p = random_rnn_params(s, 4, 1);
      std::vector<double> x = random_values(size_t(s.T) * s.B * s.I, 2);
      std::vector<double> h0 = random_values(size_t(s.B) * s.H, 3);
      std::vector<double> c0 = random_values(size_t(s.B) * s.H, 4);
      reference::RnnMasks masks;
      if (with_dropout) {
        masks.x = random_mask(size_t(s.B) * s.I, 0.3, 5);
        masks.h = random_mask(size_t(s.B) * s.H, 0.3, 6);
      }
      const auto r_out = random_values(size_t(s.T) * s.B * s.H, 7);
      const auto r_h = random_values(size_t(s.B) * s.H, 8);
      const auto r_c = random_values(size_t(s.B) * s.H, 9);
      const auto loss = [&] {
        const auto f = reference::lstm_forward(s, p, x, h0, c0, masks, reverse);
        return dot(f.out, r_out) + dot(f.h_n, r_h) + dot(f.c_n, r_c);
      };
      const auto fwd = reference::lstm_forward(s, p, x, h0, c0, masks, reverse);
      const auto g = reference::lstm_backward(s, p, x, h0, c0, masks, reverse, fwd, r_out, r_h, r_c);
      const Tolerance fd{1e-7, 1e-5};  // central differences with h = 1e-6 in double
      SCOPED_TRACE(std::string(reverse ? "reverse" : "forward") + (with_dropout ? ", dropout" : ""));
      EXPECT_TRUE(all_close("dx", g.dx, finite_difference(x, loss), fd));
      EXPECT_TRUE(all_close("dh0", g.dh0, finite_difference(h0, loss), fd));
      EXPECT_TRUE(all_close("dc0", g.dc0, finite_difference(c0, loss), fd));
      EXPECT_TRUE(all_close("dw_ih", g.dw_ih, finite_difference(p.w_ih, loss), fd));
      EXPECT_TRUE(all_close("dw_hh", g.dw_hh, finite_difference(p.w_hh, loss), fd));
      EXPECT_TRUE(all_close("db_ih", g.db_ih, finite_difference(p.b_ih, loss), fd));
      EXPECT_TRUE(all_close("db_hh", g.db_hh, finite_difference(p.b_hh, loss), fd));
    }
  }
}

// Runs forward (and backward) of one case on the device and the reference and compares.
// steps: how the layer runs its time steps (Lstm::steps); unset, the context's (the device's
// family: the CPU shape's fused steps on PoCL, the SIMT shape's where GESTURECL_KERNEL_FAMILY=simt).
void check_lstm(const RnnCase& c, bool reverse, bool backward, std::optional<Steps> steps = std::nullopt,
                Context& ctx = test_context()) {
  const RnnShape& s = c.shape;
  const size_t TBI = size_t(s.T) * s.B * s.I, TBH = size_t(s.T) * s.B * s.H, BH = size_t(s.B) * s.H;
  const reference::RnnParams p = random_rnn_params(s, 4, 11);
  const auto x = random_values(TBI, 12), h0 = random_values(BH, 13), c0 = random_values(BH, 14);
  nn::Lstm lstm(ctx, "lstm", s.I, s.H, reverse);
  upload_params(lstm, p);
  if (steps) lstm.steps = *steps;
  lstm.dropout = {c.p_input, c.p_recurrent};
  const bool train = c.p_input > 0 || c.p_recurrent > 0;

  GuardedBuffer x_dev(ctx, x), h0_dev(ctx, h0), c0_dev(ctx, c0), out(ctx, TBH);
  lstm.forward(*x_dev, s.T, s.B, {out.get(), s.H, 0}, h0_dev.get(), c0_dev.get(), train,
               {2024, 3, 10});
  EXPECT_TRUE(out.guards_intact("out"));
  const reference::RnnMasks masks = device_masks(lstm, s.B);
  const auto ref = reference::lstm_forward(s, p, x, h0, c0, masks, reverse);
  EXPECT_TRUE(all_close("out", out.download(), ref.out, kFloatTolerance));
  std::vector<float> h_n = lstm.h_n().download(), c_n = lstm.c_n().download();
  h_n.resize(BH);
  c_n.resize(BH);
  EXPECT_TRUE(all_close("h_n", h_n, ref.h_n, kFloatTolerance));
  EXPECT_TRUE(all_close("c_n", c_n, ref.c_n, kFloatTolerance));
  if (!backward) return;

  const auto dout = random_values(TBH, 15), dh_n = random_values(BH, 16), dc_n = random_values(BH, 17);
  GuardedBuffer dout_dev(ctx, dout), dh_n_dev(ctx, dh_n), dc_n_dev(ctx, dc_n);
  GuardedBuffer dx(ctx, TBI), dh0(ctx, BH), dc0(ctx, BH);
  lstm.backward({dout_dev.get(), s.H, 0}, dh_n_dev.get(), dc_n_dev.get(), dx.get(), false,
                dh0.get(), dc0.get());
  EXPECT_TRUE(dx.guards_intact("dx"));
  EXPECT_TRUE(dh0.guards_intact("dh0"));
  EXPECT_TRUE(dc0.guards_intact("dc0"));
  const auto g = reference::lstm_backward(s, p, x, h0, c0, masks, reverse, ref, dout, dh_n, dc_n);
  const Tolerance tol = grad_tolerance(s);
  EXPECT_TRUE(all_close("dx", dx.download(), g.dx, tol));
  EXPECT_TRUE(all_close("dh0", dh0.download(), g.dh0, tol));
  EXPECT_TRUE(all_close("dc0", dc0.download(), g.dc0, tol));
  expect_param_grads(lstm, g, tol);
}

class LstmSweep : public ::testing::TestWithParam<RnnCase> {};

TEST_P(LstmSweep, ForwardMatchesReference) { check_lstm(GetParam(), false, false); }
TEST_P(LstmSweep, BackwardMatchesReference) { check_lstm(GetParam(), false, true); }
TEST_P(LstmSweep, ReverseBackwardMatchesReference) { check_lstm(GetParam(), true, true); }
// The SIMT shape's steps (lstm_forward_step_simt, lstm_backward_step_simt) at every shape of the
// sweep, on whatever device the tests run: any H, batch and width tails of its work-groups.
TEST_P(LstmSweep, SimtBackwardMatchesReference) { check_lstm(GetParam(), false, true, Steps::Simt); }
TEST_P(LstmSweep, SimtReverseBackwardMatchesReference) { check_lstm(GetParam(), true, true, Steps::Simt); }

INSTANTIATE_TEST_SUITE_P(Shapes, LstmSweep, ::testing::ValuesIn(rnn_sweep()), case_name);

class LstmFusedStep : public ::testing::TestWithParam<RnnCase> {};
TEST_P(LstmFusedStep, BackwardMatchesReference) { check_lstm(GetParam(), false, true); }
TEST_P(LstmFusedStep, ReverseBackwardMatchesReference) { check_lstm(GetParam(), true, true); }
TEST_P(LstmFusedStep, UnfusedBackwardMatchesReference) { check_lstm(GetParam(), false, true, Steps::Gemm); }
TEST_P(LstmFusedStep, SimtStagedBackwardMatchesReference) {
  check_lstm(GetParam(), false, true, Steps::Simt, simt_staged_context());
}
TEST_P(LstmFusedStep, SimtStagedReverseBackwardMatchesReference) {
  check_lstm(GetParam(), true, true, Steps::Simt, simt_staged_context());
}
INSTANTIATE_TEST_SUITE_P(Shapes, LstmFusedStep, ::testing::ValuesIn(lstm_fused_step_shapes()), case_name);

// The widest layer a config allows (config/config.cpp: H up to 4096). In the passes form one
// work-item of the fused backward step would loop past llvmpipe's budget there, and rusticl
// returned wrong gradients; the layer takes the unfused steps instead (Lstm::backward_step_fits).
TEST(LstmWidest, BackwardStepStaysWithinTheLoopBudget) {
  EXPECT_TRUE(nn::Lstm::backward_step_fits(4064, false));
  EXPECT_FALSE(nn::Lstm::backward_step_fits(4096, false));
  EXPECT_TRUE(nn::Lstm::backward_step_fits(4096, true));
}
TEST(LstmWidest, BackwardMatchesReference) {
  check_lstm({"T2_B5_I3_H4096", {2, 5, 3, 4096}}, false, true);
}

class LstmPaper : public ::testing::TestWithParam<RnnCase> {};
TEST_P(LstmPaper, BackwardMatchesReference) { check_lstm(GetParam(), false, true); }
TEST_P(LstmPaper, UnfusedBackwardMatchesReference) { check_lstm(GetParam(), false, true, Steps::Gemm); }
TEST_P(LstmPaper, SimtBackwardMatchesReference) { check_lstm(GetParam(), false, true, Steps::Simt); }
TEST_P(LstmPaper, SimtStagedBackwardMatchesReference) {
  check_lstm(GetParam(), false, true, Steps::Simt, simt_staged_context());
}
INSTANTIATE_TEST_SUITE_P(Sizes, LstmPaper, ::testing::ValuesIn(rnn_paper_sizes()), case_name);

// The logs behind the benchmarks' oneDNN floor of a training step: a recurrent layer's passes
// are recorded with their shapes, its own GEMMs are not (they are inside those passes), and a
// dense layer's GEMMs are, one entry per run() call.
TEST(Lstm, PassesAreLoggedWithTheirShapesAndTheirGemmsAreNot) {
  Context& ctx = test_context();
  const int T = 3, B = 2, I = 5, H = 8, O = 4;
  nn::Lstm lstm(ctx, "lstm", I, H);
  nn::Dense dense(ctx, "fc", H, O);
  Buffer<float> x(ctx, std::vector<float>(size_t(T) * B * I, 0.1f)), out(ctx, size_t(T) * B * H);
  Buffer<float> y(ctx, size_t(T) * B * O), dy(ctx, std::vector<float>(size_t(T) * B * O, 0.01f));
  Buffer<float> dout(ctx, size_t(T) * B * H);
  nn::RecurrentCallLog rnn_log;
  nn::GemmCallLog gemm_log;
  lstm.forward(x, T, B, {&out, H, 0}, nullptr, nullptr, false);
  dense.forward(out, T * B, y);
  dense.backward(dy, &dout);
  lstm.backward({&dout, H, 0}, nullptr, nullptr, nullptr, false);
  ctx.finish();
  ASSERT_EQ(rnn_log.calls.size(), 2u);
  for (const nn::RecurrentCall& c : rnn_log.calls) {
    EXPECT_EQ(c.gates, 4);
    EXPECT_EQ(c.T, T);
    EXPECT_EQ(c.B, B);
    EXPECT_EQ(c.I, I);
    EXPECT_EQ(c.H, H);
  }
  EXPECT_FALSE(rnn_log.calls[0].backward);
  EXPECT_TRUE(rnn_log.calls[1].backward);
  // Dense: forward y = x W^T (NN on the transposed weight), backward dW (TN) and dx (NN).
  ASSERT_EQ(gemm_log.calls.size(), 3u);
  EXPECT_EQ(gemm_log.calls[0].M, T * B);
  EXPECT_EQ(gemm_log.calls[0].N, O);
  EXPECT_EQ(gemm_log.calls[0].K, H);
  EXPECT_EQ(gemm_log.calls[1].form, nn::GemmForm::TN);
  EXPECT_THROW(nn::GemmCallLog second, BackendError);
}

// At I 32, H 128, T*B 160: the input projection reads W_ih^T's panels, and both steps are
// fused (W_hh's gate blocks forward, its panels backward).
// The fused steps' arguments are bound by position and checked by name when the layer is made:
// two parameters of the same type swapped in the kernel source (here c_prev_off and c_off of
// the forward step, which no count or type check sees) are refused, naming both.
TEST(Lstm, AFusedStepWhoseParametersWereReorderedIsRefusedWhenTheLayerIsMade) {
  Context probe(select_device_from_env());
  if (Kernel(probe, {"rnn.cl", "lstm.cl"}, "lstm_forward_step").arg_names().empty()) {
    GTEST_SKIP() << "this driver reports no argument names";
  }
  testing::ScratchDir dir("gesturecl_lstm_kernels");
  const std::string lstm = kernel_source("lstm.cl");
  const std::string from = "const int c_prev_off##n,           \\\n      const int c_off##n,";
  const std::size_t at = lstm.find(from);
  ASSERT_NE(at, std::string::npos) << "the forward step's parameter list changed; update this test";
  std::string swapped = lstm;
  swapped.replace(at, from.size(), "const int c_off##n,           \\\n      const int c_prev_off##n,");
  for (const std::string& file : embedded_kernel_files()) {
    std::ofstream(dir.path() / file) << (file == "lstm.cl" ? swapped : kernel_source(file));
  }
  testing::ScopedEnv use("GESTURECL_KERNEL_DIR", dir.path().string().c_str());
  Context ctx(select_device_from_env());
  try {
    nn::Lstm layer(ctx, "lstm", 8, 8, false);
    FAIL() << "the swapped parameters were not seen";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("lstm_forward_step: argument 5 is 'c_off0' in the kernel source, the host "
                                         "binds 'c_prev_off0' there"),
              std::string::npos)
        << e.what();
  }
}

TEST(Lstm, WeightLayoutsFollowTheWeights) {
  Context& ctx = test_context();
  const RnnShape s{4, 40, 32, 128};
  nn::Lstm cached(ctx, "lstm", s.I, s.H), fresh(ctx, "lstm", s.I, s.H);
  for (nn::Lstm* l : {&cached, &fresh}) {
    upload_params(*l, random_rnn_params(s, 4, 31));
    l->dropout = {0.2f, 0.3f};
  }
  Buffer<float> x(ctx, to_float(random_values(size_t(s.T) * s.B * s.I, 32)));
  Buffer<float> dout(ctx, to_float(random_values(size_t(s.T) * s.B * s.H, 33)));
  Buffer<float> out(ctx, size_t(s.T) * s.B * s.H), dx(ctx, x.size());
  const auto run = [&](nn::Lstm& l) {
    l.forward(x, s.T, s.B, {&out, s.H, 0}, nullptr, nullptr, true, {3, 1, 0});
    l.backward({&dout, s.H, 0}, nullptr, nullptr, &dx, false);
    std::vector<std::vector<float>> got{out.download(), dx.download()};
    for (nn::Param* p : l.params()) got.push_back(p->grad.download());
    return got;
  };
  check_weight_layouts_follow_the_weights(ctx, cached, fresh, random_rnn_params(s, 4, 34), run);
}

TEST(Lstm, BackwardAccumulatesParameterGradients) {
  Context& ctx = test_context();
  const RnnShape s{3, 2, 4, 5};
  nn::Lstm lstm(ctx, "lstm", s.I, s.H);
  upload_params(lstm, random_rnn_params(s, 4, 21));
  const auto x = random_values(size_t(s.T) * s.B * s.I, 22);
  const auto dout = random_values(size_t(s.T) * s.B * s.H, 23);
  Buffer<float> x_dev(ctx, to_float(x)), out(ctx, size_t(s.T) * s.B * s.H), dout_dev(ctx, to_float(dout));
  lstm.forward(x_dev, s.T, s.B, {&out, s.H, 0}, nullptr, nullptr, false);
  lstm.backward({&dout_dev, s.H, 0}, nullptr, nullptr, nullptr, false);
  const std::vector<float> once = lstm.weight_hh.grad.download();
  lstm.backward({&dout_dev, s.H, 0}, nullptr, nullptr, nullptr, false);
  const std::vector<float> twice = lstm.weight_hh.grad.download();
  std::vector<double> doubled(once.size());
  for (size_t i = 0; i < once.size(); ++i) doubled[i] = 2.0 * once[i];
  EXPECT_TRUE(all_close("2 x grad", twice, doubled, kFloatTolerance));
}

}  // namespace
}  // namespace gesturecl
