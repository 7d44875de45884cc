// GRU: the reference backward against finite differences of the reference forward, and the
// device layer (nn/layers/gru.hpp, kernels/gru.cl) against the reference, forward and backward, over
// the shape sweep and the paper's sizes, with guard regions around every output.
#include <gtest/gtest.h>

#include "nn/layers/gru.hpp"
#include "conformance/reference/gru.hpp"
#include "tests/rnn_test_util.hpp"
#include "tests/test_context.hpp"

namespace gesturecl {
namespace {

using namespace testing;
using reference::RnnShape;

TEST(Gru, ReferenceBackwardMatchesFiniteDifferences) {
  for (const bool reverse : {false, true}) {
    for (const bool with_dropout : {false, true}) {
      const RnnShape s{4, 2, 3, 5};
      reference::RnnParams p = random_rnn_params(s, 3, 1);
      std::vector<double> x = random_values(size_t(s.T) * s.B * s.I, 2);
      std::vector<double> h0 = random_values(size_t(s.B) * s.H, 3);
      reference::RnnMasks masks;
      if (with_dropout) {
        masks.x = random_mask(size_t(s.B) * s.I, 0.3, 5);
        masks.h = random_mask(size_t(s.B) * s.H, 0.3, 6);
      }
      const auto r_out = random_values(size_t(s.T) * s.B * s.H, 7);
      const auto r_h = random_values(size_t(s.B) * s.H, 8);
      const auto loss = [&] {
        const auto f = reference::gru_forward(s, p, x, h0, masks, reverse);
        return dot(f.out, r_out) + dot(f.h_n, r_h);
      };
      const auto fwd = reference::gru_forward(s, p, x, h0, masks, reverse);
      const auto g = reference::gru_backward(s, p, x, h0, masks, reverse, fwd, r_out, r_h);
      const Tolerance fd{1e-7, 1e-5};  // central differences with h = 1e-6 in double
      SCOPED_TRACE(std::string(reverse ? "reverse" : "forward") + (with_dropout ? ", dropout" : ""));
      EXPECT_TRUE(all_close("dx", g.dx, finite_difference(x, loss), fd));
      EXPECT_TRUE(all_close("dh0", g.dh0, finite_difference(h0, loss), fd));
      EXPECT_TRUE(all_close("dw_ih", g.dw_ih, finite_difference(p.w_ih, loss), fd));
      EXPECT_TRUE(all_close("dw_hh", g.dw_hh, finite_difference(p.w_hh, loss), fd));
      EXPECT_TRUE(all_close("db_ih", g.db_ih, finite_difference(p.b_ih, loss), fd));
      EXPECT_TRUE(all_close("db_hh", g.db_hh, finite_difference(p.b_hh, loss), fd));
    }
  }
}

// steps: how the layer runs its time steps (Gru::steps); unset, the context's (check_lstm).
void check_gru(const RnnCase& c, bool reverse, bool backward, std::optional<Steps> steps = std::nullopt,
                Context& ctx = test_context()) {
  const RnnShape& s = c.shape;
  const size_t TBI = size_t(s.T) * s.B * s.I, TBH = size_t(s.T) * s.B * s.H, BH = size_t(s.B) * s.H;
  const reference::RnnParams p = random_rnn_params(s, 3, 31);
  const auto x = random_values(TBI, 32), h0 = random_values(BH, 33);
  nn::Gru gru(ctx, "gru", s.I, s.H, reverse);
  upload_params(gru, p);
  if (steps) gru.steps = *steps;
  gru.dropout = {c.p_input, c.p_recurrent};
  const bool train = c.p_input > 0 || c.p_recurrent > 0;

  GuardedBuffer x_dev(ctx, x), h0_dev(ctx, h0), out(ctx, TBH);
  gru.forward(*x_dev, s.T, s.B, {out.get(), s.H, 0}, h0_dev.get(), train, {77, 5, 20});
  EXPECT_TRUE(out.guards_intact("out"));
  const reference::RnnMasks masks = device_masks(gru, s.B);
  const auto ref = reference::gru_forward(s, p, x, h0, masks, reverse);
  EXPECT_TRUE(all_close("out", out.download(), ref.out, kFloatTolerance));
  std::vector<float> h_n = gru.h_n().download();
  h_n.resize(BH);
  EXPECT_TRUE(all_close("h_n", h_n, ref.h_n, kFloatTolerance));
  if (!backward) return;

  const auto dout = random_values(TBH, 34), dh_n = random_values(BH, 35);
  GuardedBuffer dout_dev(ctx, dout), dh_n_dev(ctx, dh_n), dx(ctx, TBI), dh0(ctx, BH);
  gru.backward({dout_dev.get(), s.H, 0}, dh_n_dev.get(), dx.get(), false, dh0.get());
  EXPECT_TRUE(dx.guards_intact("dx"));
  EXPECT_TRUE(dh0.guards_intact("dh0"));
  const auto g = reference::gru_backward(s, p, x, h0, masks, reverse, ref, dout, dh_n);
  const Tolerance tol = grad_tolerance(s);
  EXPECT_TRUE(all_close("dx", dx.download(), g.dx, tol));
  EXPECT_TRUE(all_close("dh0", dh0.download(), g.dh0, tol));
  expect_param_grads(gru, g, tol);
}

class GruSweep : public ::testing::TestWithParam<RnnCase> {};

TEST_P(GruSweep, ForwardMatchesReference) { check_gru(GetParam(), false, false); }
TEST_P(GruSweep, BackwardMatchesReference) { check_gru(GetParam(), false, true); }
TEST_P(GruSweep, ReverseBackwardMatchesReference) { check_gru(GetParam(), true, true); }
// The SIMT shape's steps (gru_forward_step_simt, gru_backward_step_simt) at every shape of the sweep.
TEST_P(GruSweep, SimtBackwardMatchesReference) { check_gru(GetParam(), false, true, Steps::Simt); }
TEST_P(GruSweep, SimtReverseBackwardMatchesReference) { check_gru(GetParam(), true, true, Steps::Simt); }

INSTANTIATE_TEST_SUITE_P(Shapes, GruSweep, ::testing::ValuesIn(rnn_sweep()), case_name);

// Shapes of the fused forward step (H % 16 == 0), with batch tails (B not a multiple of the
// tile's 8 rows, or of the 4-row build's, used below 8), B = 1 (generation) and B = 3 (the
// one-row build, used below 4) and dropout; each also with the fused kernel switched off.
std::vector<RnnCase> fused_step_shapes() {
  return {{"T5_B1_I7_H16", {5, 1, 7, 16}},
          {"T4_B3_I9_H32", {4, 3, 9, 32}},
          {"T4_B5_I33_H32_dropout", {4, 5, 33, 32}, 0.3f, 0.2f},
          {"T3_B8_I5_H48", {3, 8, 5, 48}},
          {"T3_B13_I5_H32_dropout", {3, 13, 5, 32}, 0.2f, 0.3f},
          {"T6_B7_I16_H64_dropout", {6, 7, 16, 64}, 0.5f, 0.4f}};
}
class GruFusedStep : public ::testing::TestWithParam<RnnCase> {};
TEST_P(GruFusedStep, BackwardMatchesReference) { check_gru(GetParam(), false, true); }
TEST_P(GruFusedStep, ReverseBackwardMatchesReference) { check_gru(GetParam(), true, true); }
TEST_P(GruFusedStep, UnfusedBackwardMatchesReference) { check_gru(GetParam(), false, true, Steps::Gemm); }
TEST_P(GruFusedStep, SimtBackwardMatchesReference) { check_gru(GetParam(), false, true, Steps::Simt); }
TEST_P(GruFusedStep, SimtStagedBackwardMatchesReference) {
  check_gru(GetParam(), false, true, Steps::Simt, simt_staged_context());
}
TEST_P(GruFusedStep, SimtStagedReverseBackwardMatchesReference) {
  check_gru(GetParam(), true, true, Steps::Simt, simt_staged_context());
}
INSTANTIATE_TEST_SUITE_P(Shapes, GruFusedStep, ::testing::ValuesIn(fused_step_shapes()), case_name);

// Under B = 4 the fused forward runs many steps a launch (gru_forward_steps, one work-item):
// the same bits as gru_forward_step a launch a step, forward (out, h_n) and through the backward
// (which reads the activations and products the forward stored), in both directions, with
// dropout, chained over several launches; and a launch per max_steps_per_launch steps.
TEST(Gru, ManyStepsALaunchGiveTheBitsOfOneStepALaunch) {
  Context& ctx = test_context();
  // H 256: 31 steps a launch by default, half llvmpipe's loop budget (run_rusticl.sh runs this
  // test there, where a trip past the budget ends the loop silently: this test found that 62
  // steps a launch, the whole budget by the source's count of trips, went past it).
  for (const RnnShape s : {RnnShape{150, 1, 7, 16}, RnnShape{40, 3, 9, 64}, RnnShape{130, 1, 8, 256}}) {
    for (const bool reverse : {false, true}) {
      SCOPED_TRACE("T " + std::to_string(s.T) + " B " + std::to_string(s.B) + " H " + std::to_string(s.H) +
                   (reverse ? " reverse" : ""));
      const reference::RnnParams p = random_rnn_params(s, 3, 61);
      Buffer<float> x(ctx, to_float(random_values(size_t(s.T) * s.B * s.I, 62)));
      Buffer<float> h0(ctx, to_float(random_values(size_t(s.B) * s.H, 63)));
      Buffer<float> dout(ctx, to_float(random_values(size_t(s.T) * s.B * s.H, 64)));
      const std::vector<int> pers = {1, 7, 0};  // a launch a step, 7 a launch, the default
      std::vector<std::vector<float>> outs, dxs, grads;
      std::vector<std::uint64_t> launches;
      for (const int per : pers) {
        nn::Gru gru(ctx, "gru", s.I, s.H, reverse);
        upload_params(gru, p);
        gru.steps = Steps::Fused;
        gru.max_steps_per_launch = per;
        gru.dropout = {0.2f, 0.3f};
        Buffer<float> out(ctx, size_t(s.T) * s.B * s.H), dx(ctx, x.size());
        const std::uint64_t before = ctx.launch_count();
        gru.forward(x, s.T, s.B, {&out, s.H, 0}, &h0, true, {5, 6, 7});
        launches.push_back(ctx.launch_count() - before);
        gru.backward({&dout, s.H, 0}, nullptr, &dx, false);
        outs.push_back(out.download());
        std::vector<float> h_n = gru.h_n().download();
        outs.back().insert(outs.back().end(), h_n.begin(), h_n.begin() + long(s.B) * s.H);
        dxs.push_back(dx.download());
        grads.emplace_back();
        for (nn::Param* q : gru.params()) {
          const std::vector<float> g = q->grad.download();
          grads.back().insert(grads.back().end(), g.begin(), g.begin() + long(q->count()));
        }
      }
      for (size_t i = 1; i < pers.size(); ++i) {
        SCOPED_TRACE("at most " + std::to_string(pers[i]) + " steps a launch (0: the default)");
        EXPECT_TRUE(outs[0] == outs[i]) << "out and h_n";
        EXPECT_TRUE(dxs[0] == dxs[i]) << "dx";
        EXPECT_TRUE(grads[0] == grads[i]) << "parameter gradients";
      }
      EXPECT_EQ(launches[0] - launches[1], std::uint64_t(s.T - (s.T + 6) / 7)) << "a launch per 7 steps";
      if (s.H == 256) {
        EXPECT_EQ(launches[0] - launches[2], std::uint64_t(s.T - (s.T + 30) / 31)) << "31 a launch";
      }
    }
  }
}

// Where H % 32 == 0 the backward's time loop is one launch a step (gru_backward_step) instead
// of the pointwise kernel and the product's GEMM (which the last step needs only for dh0): T - 1
// launches fewer, with dh0 or without it.
TEST(Gru, FusedBackwardIsOneLaunchAStep) {
  Context& ctx = test_context();
  const RnnShape s{6, 9, 5, 64};
  Buffer<float> x(ctx, to_float(random_values(size_t(s.T) * s.B * s.I, 51)));
  Buffer<float> dout(ctx, to_float(random_values(size_t(s.T) * s.B * s.H, 52)));
  Buffer<float> out(ctx, size_t(s.T) * s.B * s.H), dx(ctx, x.size()), dh0(ctx, size_t(s.B) * s.H);
  for (const bool want_dh0 : {false, true}) {
    std::uint64_t launches[2] = {0, 0};
    for (const bool fused : {false, true}) {
      nn::Gru gru(ctx, "gru", s.I, s.H);
      upload_params(gru, random_rnn_params(s, 3, 53));
      if (!fused) gru.steps = Steps::Gemm;
      gru.forward(x, s.T, s.B, {&out, s.H, 0}, nullptr, false);
      // The second backward is counted: the first also lays out W_hh (the CPU shape's and the
      // GEMM steps' column panels; the SIMT steps read W_hh as it is).
      gru.backward({&dout, s.H, 0}, nullptr, &dx, false, want_dh0 ? &dh0 : nullptr);
      const std::uint64_t before = ctx.launch_count();
      gru.backward({&dout, s.H, 0}, nullptr, &dx, false, want_dh0 ? &dh0 : nullptr);
      launches[fused] = ctx.launch_count() - before;
    }
    EXPECT_EQ(launches[0] - launches[1], std::uint64_t(s.T - 1)) << (want_dh0 ? "with dh0" : "without dh0");
  }
}

class GruPaper : public ::testing::TestWithParam<RnnCase> {};
TEST_P(GruPaper, BackwardMatchesReference) { check_gru(GetParam(), false, true); }
TEST_P(GruPaper, UnfusedBackwardMatchesReference) { check_gru(GetParam(), false, true, Steps::Gemm); }
TEST_P(GruPaper, SimtBackwardMatchesReference) { check_gru(GetParam(), false, true, Steps::Simt); }
TEST_P(GruPaper, SimtStagedBackwardMatchesReference) {
  check_gru(GetParam(), false, true, Steps::Simt, simt_staged_context());
}
INSTANTIATE_TEST_SUITE_P(Sizes, GruPaper, ::testing::ValuesIn(rnn_paper_sizes()), case_name);

// At I 32, H 192, T*B 160: the input projection reads W_ih^T's panels (3H = 576) and the
// forward step is fused (W_hh's gate blocks).
TEST(Gru, WeightLayoutsFollowTheWeights) {
  Context& ctx = test_context();
  const RnnShape s{4, 40, 32, 192};
  nn::Gru cached(ctx, "gru", s.I, s.H), fresh(ctx, "gru", s.I, s.H);
  for (nn::Gru* l : {&cached, &fresh}) {
    upload_params(*l, random_rnn_params(s, 3, 41));
    l->dropout = {0.2f, 0.3f};
  }
  Buffer<float> x(ctx, to_float(random_values(size_t(s.T) * s.B * s.I, 42)));
  Buffer<float> dout(ctx, to_float(random_values(size_t(s.T) * s.B * s.H, 43)));
  Buffer<float> out(ctx, size_t(s.T) * s.B * s.H), dx(ctx, x.size());
  const auto run = [&](nn::Gru& l) {
    l.forward(x, s.T, s.B, {&out, s.H, 0}, nullptr, true, {3, 1, 0});
    l.backward({&dout, s.H, 0}, nullptr, &dx, false, nullptr);
    std::vector<std::vector<float>> got{out.download(), dx.download()};
    for (nn::Param* p : l.params()) got.push_back(p->grad.download());
    return got;
  };
  check_weight_layouts_follow_the_weights(ctx, cached, fresh, random_rnn_params(s, 3, 44), run);
}

}  // namespace
}  // namespace gesturecl
