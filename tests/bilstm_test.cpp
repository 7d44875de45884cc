// Bidirectional LSTM: the reference backward against finite differences, and the device layer
// (nn/layers/lstm.hpp BiLstm) against the reference: the two directions' outputs concatenated per step,
// gradients from the sequence output and from both final states.
#include <gtest/gtest.h>

#include "nn/layers/lstm.hpp"
#include "conformance/reference/bilstm.hpp"
#include "tests/rnn_test_util.hpp"
#include "tests/test_context.hpp"

namespace gesturecl {
namespace {

using namespace testing;
using reference::RnnShape;

TEST(BiLstm, ReferenceBackwardMatchesFiniteDifferences) {
  const RnnShape s{3, 2, 3, 4};
  reference::RnnParams pf = random_rnn_params(s, 4, 1), pr = random_rnn_params(s, 4, 11);
  std::vector<double> x = random_values(size_t(s.T) * s.B * s.I, 2);
  const reference::RnnMasks mf{random_mask(size_t(s.B) * s.I, 0.4, 3), random_mask(size_t(s.B) * s.H, 0.3, 4)};
  const reference::RnnMasks mr{random_mask(size_t(s.B) * s.I, 0.4, 5), random_mask(size_t(s.B) * s.H, 0.3, 6)};
  const auto r_out = random_values(size_t(s.T) * s.B * 2 * s.H, 7);
  const auto r_f = random_values(size_t(s.B) * s.H, 8), r_r = random_values(size_t(s.B) * s.H, 9);
  const auto loss = [&] {
    const auto f = reference::bilstm_forward(s, pf, pr, x, mf, mr);
    return dot(f.out, r_out) + dot(f.fwd.h_n, r_f) + dot(f.rev.h_n, r_r);
  };
  const auto fwd = reference::bilstm_forward(s, pf, pr, x, mf, mr);
  const auto g = reference::bilstm_backward(s, pf, pr, x, mf, mr, fwd, r_out, r_f, r_r);
  const Tolerance fd{1e-7, 1e-5};  // central differences with h = 1e-6 in double
  EXPECT_TRUE(all_close("dx", g.dx, finite_difference(x, loss), fd));
  EXPECT_TRUE(all_close("dw_ih", g.fwd.dw_ih, finite_difference(pf.w_ih, loss), fd));
  EXPECT_TRUE(all_close("dw_hh", g.fwd.dw_hh, finite_difference(pf.w_hh, loss), fd));
  EXPECT_TRUE(all_close("dw_ih_reverse", g.rev.dw_ih, finite_difference(pr.w_ih, loss), fd));
  EXPECT_TRUE(all_close("dw_hh_reverse", g.rev.dw_hh, finite_difference(pr.w_hh, loss), fd));
  EXPECT_TRUE(all_close("db_ih_reverse", g.rev.db_ih, finite_difference(pr.b_ih, loss), fd));
  EXPECT_TRUE(all_close("db_hh_reverse", g.rev.db_hh, finite_difference(pr.b_hh, loss), fd));
}

// paired: the directions' fused steps in one launch (BiLstm::paired_steps); steps: how both
// directions run their steps (unset: the context's, check_lstm).
void check_bilstm(const RnnCase& c, bool backward, bool paired = true, std::optional<Steps> steps = std::nullopt) {
  Context& ctx = test_context();
  const RnnShape& s = c.shape;
  const size_t TBI = size_t(s.T) * s.B * s.I, TB2H = size_t(s.T) * s.B * 2 * s.H, BH = size_t(s.B) * s.H;
  const reference::RnnParams pf = random_rnn_params(s, 4, 41), pr = random_rnn_params(s, 4, 51);
  const auto x = random_values(TBI, 42);
  nn::BiLstm bilstm(ctx, "bilstm", s.I, s.H);
  upload_params(bilstm.forward_direction(), pf);
  upload_params(bilstm.reverse_direction(), pr);
  bilstm.set_dropout({c.p_input, c.p_recurrent});
  bilstm.paired_steps = paired;
  if (steps) bilstm.forward_direction().steps = bilstm.reverse_direction().steps = *steps;
  const bool train = c.p_input > 0 || c.p_recurrent > 0;
  EXPECT_EQ(bilstm.params()[4]->name, "bilstm.weight_ih_l0_reverse");

  GuardedBuffer x_dev(ctx, x), out(ctx, TB2H);
  bilstm.forward(*x_dev, s.T, s.B, *out, train, {99, 1, 30});
  EXPECT_TRUE(out.guards_intact("out"));
  const auto mf = device_masks(bilstm.forward_direction(), s.B);
  const auto mr = device_masks(bilstm.reverse_direction(), s.B);
  const auto ref = reference::bilstm_forward(s, pf, pr, x, mf, mr);
  EXPECT_TRUE(all_close("out", out.download(), ref.out, kFloatTolerance));
  if (!backward) return;

  const auto dout = random_values(TB2H, 43), dh_f = random_values(BH, 44), dh_r = random_values(BH, 45);
  GuardedBuffer dout_dev(ctx, dout), dh_f_dev(ctx, dh_f), dh_r_dev(ctx, dh_r), dx(ctx, TBI);
  bilstm.backward(dout_dev.get(), dh_f_dev.get(), dh_r_dev.get(), dx.get());
  EXPECT_TRUE(dx.guards_intact("dx"));
  const auto g = reference::bilstm_backward(s, pf, pr, x, mf, mr, ref, dout, dh_f, dh_r);
  const Tolerance tol = grad_tolerance(s);
  EXPECT_TRUE(all_close("dx", dx.download(), g.dx, tol));
  expect_param_grads(bilstm.forward_direction(), g.fwd, tol);
  expect_param_grads(bilstm.reverse_direction(), g.rev, tol);
}

// The paired launches compute what the directions one after the other compute, bit for bit:
// outputs, dx and every parameter gradient.
void check_paired_is_sequential(const RnnCase& c, std::optional<Steps> steps = std::nullopt) {
  Context& ctx = test_context();
  const RnnShape& s = c.shape;
  const size_t TBI = size_t(s.T) * s.B * s.I, TB2H = size_t(s.T) * s.B * 2 * s.H, BH = size_t(s.B) * s.H;
  const reference::RnnParams pf = random_rnn_params(s, 4, 61), pr = random_rnn_params(s, 4, 71);
  Buffer<float> x(ctx, to_float(random_values(TBI, 62))), dout(ctx, to_float(random_values(TB2H, 63)));
  Buffer<float> dh_f(ctx, to_float(random_values(BH, 64))), dh_r(ctx, to_float(random_values(BH, 65)));
  const bool train = c.p_input > 0 || c.p_recurrent > 0;
  std::vector<std::vector<float>> results[2];
  for (int paired = 0; paired < 2; ++paired) {
    nn::BiLstm bilstm(ctx, "bilstm", s.I, s.H);
    upload_params(bilstm.forward_direction(), pf);
    upload_params(bilstm.reverse_direction(), pr);
    bilstm.set_dropout({c.p_input, c.p_recurrent});
    bilstm.paired_steps = paired == 1;
    if (steps) bilstm.forward_direction().steps = bilstm.reverse_direction().steps = *steps;
    Buffer<float> out(ctx, TB2H), dx(ctx, TBI);
    bilstm.forward(x, s.T, s.B, out, train, {5, 2, 40});
    bilstm.backward(&dout, &dh_f, &dh_r, &dx);
    results[paired].push_back(out.download());
    results[paired].push_back(dx.download());
    for (nn::Param* p : bilstm.params()) results[paired].push_back(p->grad.download());
  }
  ASSERT_EQ(results[0].size(), results[1].size());
  for (size_t i = 0; i < results[0].size(); ++i) EXPECT_EQ(results[1][i], results[0][i]) << "tensor " << i;
}

class BiLstmSweep : public ::testing::TestWithParam<RnnCase> {};
TEST_P(BiLstmSweep, ForwardMatchesReference) { check_bilstm(GetParam(), false); }
TEST_P(BiLstmSweep, BackwardMatchesReference) { check_bilstm(GetParam(), true); }
INSTANTIATE_TEST_SUITE_P(Shapes, BiLstmSweep, ::testing::ValuesIn(rnn_sweep()), case_name);

class BiLstmFusedStep : public ::testing::TestWithParam<RnnCase> {};
TEST_P(BiLstmFusedStep, BackwardMatchesReference) { check_bilstm(GetParam(), true); }
TEST_P(BiLstmFusedStep, UnpairedBackwardMatchesReference) { check_bilstm(GetParam(), true, false); }
TEST_P(BiLstmFusedStep, PairedIsSequentialBitForBit) { check_paired_is_sequential(GetParam()); }
// The SIMT shape's steps, the pair in one launch (dimension 2 of its grid) and one by one.
TEST_P(BiLstmFusedStep, SimtBackwardMatchesReference) { check_bilstm(GetParam(), true, true, Steps::Simt); }
TEST_P(BiLstmFusedStep, SimtPairedIsSequentialBitForBit) { check_paired_is_sequential(GetParam(), Steps::Simt); }
INSTANTIATE_TEST_SUITE_P(Shapes, BiLstmFusedStep, ::testing::ValuesIn(lstm_fused_step_shapes()), case_name);

class BiLstmPaper : public ::testing::TestWithParam<RnnCase> {};
TEST_P(BiLstmPaper, BackwardMatchesReference) { check_bilstm(GetParam(), true); }
INSTANTIATE_TEST_SUITE_P(Sizes, BiLstmPaper, ::testing::ValuesIn(rnn_paper_sizes()), case_name);

}  // namespace
}  // namespace gesturecl
