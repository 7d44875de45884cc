// Minibatch discrimination (nn/layers/minibatch.hpp, kernels/minibatch.cl): the reference backward
// against finite differences, and the device layer against the reference, forward and backward,
// including the paper's shape (batch 32, 100 frames x 63 values, 300 kernels x 5 dims).
#include <gtest/gtest.h>

#include "nn/layers/minibatch.hpp"
#include "conformance/reference/minibatch.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl {
namespace {

using namespace testing;
using reference::MinibatchShape;

struct MbdCase {
  std::string name;
  MinibatchShape shape;
};

std::vector<MbdCase> mbd_cases() {
  return {{"N1_A1_K1_C1", {1, 1, 1, 1}},       {"N3_A7_K3_C5", {3, 7, 3, 5}},
          {"N7_A33_K7_C3", {7, 33, 7, 3}},     {"N33_A93_K33_C5", {33, 93, 33, 5}},
          {"N3_A257_K93_C1", {3, 257, 93, 1}}, {"paper_N32_A6300_K300_C5", {32, 6300, 300, 5}},
          // Groups (the per-frame discriminator: T time steps of B frames): 7 groups of 3, 33 of 1
          // (nothing to compare: o = 0), and the paper's frames (100 steps of 32).
          {"N21_A7_K3_C5_groups7", {21, 7, 3, 5, 7}}, {"N33_A5_K3_C2_groups33", {33, 5, 3, 2, 33}},
          {"paper_frames_N3200_A63_K300_C5_groups100", {3200, 63, 300, 5, 100}}};
}

// W scaled so that projections are O(1) and exp(-d) stays away from 0 and 1. (The inputs x keep
// away from dM's kinks: reference::minibatch_inputs.)
std::vector<double> mbd_weight(const MinibatchShape& s, std::uint32_t seed) {
  const double k = 1.0 / std::sqrt(static_cast<double>(s.A));
  return random_values(size_t(s.A) * s.K * s.C, seed, -k, k);
}

TEST(MinibatchDiscrimination, ReferenceBackwardMatchesFiniteDifferences) {
  // Without groups, and 2 groups of 3.
  for (const MinibatchShape s : {MinibatchShape{4, 3, 2, 3}, MinibatchShape{6, 3, 2, 3, 2}}) {
    std::vector<double> x = random_values(size_t(s.N) * s.A, 1), W = mbd_weight(s, 2);
    const auto R = random_values(size_t(s.N) * (s.A + s.K), 3);
    const auto loss = [&] { return dot(reference::minibatch_forward(s, x, W), R); };
    const auto g = reference::minibatch_backward(s, x, W, R);
    const Tolerance fd{1e-7, 1e-5};  // random inputs keep every |M_i - M_j| away from the kink at 0
    EXPECT_TRUE(all_close("dx", g.dx, finite_difference(x, loss), fd));
    EXPECT_TRUE(all_close("dW", g.dW, finite_difference(W, loss), fd));
  }
}

// Groups compare within themselves: the groups' outputs are those of each group alone.
TEST(MinibatchDiscrimination, GroupsAreSeparateBatches) {
  const MinibatchShape all{6, 4, 3, 2, 2}, one{3, 4, 3, 2};
  const auto x = random_values(size_t(all.N) * all.A, 5), W = mbd_weight(all, 6);
  const auto out = reference::minibatch_forward(all, x, W);
  for (int g = 0; g < 2; ++g) {
    const std::vector<double> xg(x.begin() + g * 3 * all.A, x.begin() + (g + 1) * 3 * all.A);
    const auto want = reference::minibatch_forward(one, xg, W);
    for (size_t i = 0; i < want.size(); ++i) EXPECT_DOUBLE_EQ(out[size_t(g) * want.size() + i], want[i]);
  }
}

class MbdSweep : public ::testing::TestWithParam<MbdCase> {};

void check_mbd(const MinibatchShape& s, bool backward, bool pairs = true) {
  Context& ctx = test_context();
  const auto W = mbd_weight(s, 12), x = reference::minibatch_inputs(s, W, 11);
  nn::MinibatchDiscrimination mbd(ctx, "minibatch", s.A, s.K, s.C);
  mbd.pairs = pairs;
  EXPECT_EQ(mbd.weight.name, "minibatch.weight");
  mbd.weight.value.upload(to_float(W));
  GuardedBuffer x_dev(ctx, x), out(ctx, size_t(s.N) * (s.A + s.K));
  mbd.forward(*x_dev, s.N, *out, s.groups);
  EXPECT_TRUE(out.guards_intact("out"));
  // o sums N-1 exponentials of A-term projections.
  const Tolerance tol{1e-5 * s.N, 1e-4};
  EXPECT_TRUE(all_close("out", out.download(), reference::minibatch_forward(s, x, W), tol));
  if (!backward) return;
  const auto dout = random_values(size_t(s.N) * (s.A + s.K), 13);
  GuardedBuffer dout_dev(ctx, dout), dx(ctx, size_t(s.N) * s.A);
  mbd.backward(*dout_dev, dx.get());
  EXPECT_TRUE(dx.guards_intact("dx"));
  const auto g = reference::minibatch_backward(s, x, W, dout);
  const Tolerance gtol{2e-5 * s.N, 2e-4};
  EXPECT_TRUE(all_close("dx", dx.download(), g.dx, gtol));
  EXPECT_TRUE(all_close("dW", mbd.weight.grad.download(), g.dW, gtol));
  // With accumulate_dx the same gradient adds to what dx holds; dW accumulates again.
  const auto before = random_values(size_t(s.N) * s.A, 14);
  dx->upload(to_float(before));
  mbd.backward(*dout_dev, dx.get(), /*accumulate_dx=*/true);
  EXPECT_TRUE(dx.guards_intact("dx accumulated"));
  std::vector<double> want_dx(before), want_dW(g.dW);
  for (size_t i = 0; i < want_dx.size(); ++i) want_dx[i] += g.dx[i];
  for (double& v : want_dW) v *= 2;
  EXPECT_TRUE(all_close("dx accumulated", dx.download(), want_dx, gtol));
  EXPECT_TRUE(all_close("dW twice", mbd.weight.grad.download(), want_dW, {2 * gtol.abs, gtol.rel}));
}

TEST_P(MbdSweep, ForwardMatchesReference) { check_mbd(GetParam().shape, false); }
TEST_P(MbdSweep, BackwardMatchesReference) { check_mbd(GetParam().shape, true); }
// The row-by-row kernels (minibatch_forward, minibatch_backward: data-parallel training and
// groups above kMaxPairGroup take them) against the same reference.
TEST_P(MbdSweep, RowKernelsBackwardMatchesReference) { check_mbd(GetParam().shape, true, false); }
INSTANTIATE_TEST_SUITE_P(Shapes, MbdSweep, ::testing::ValuesIn(mbd_cases()),
                         [](const auto& info) { return info.param.name; });

// The pair kernels (each pair's distance and exp once) add the same terms in the same order as
// the row kernels: the same bits, forward and backward, with and without groups, at groups of
// one row (nothing to compare), of 3, of the paper's batch of 32 and of kMaxPairGroup, with
// K a multiple of 16 and not (the last work-item's spare lanes), C of 1, 5 and kMaxPairDims;
// past the limits the layer takes the row kernels.
TEST(MinibatchDiscrimination, PairKernelsGiveTheBitsOfTheRowKernels) {
  Context& ctx = test_context();
  const int max = nn::MinibatchDiscrimination::kMaxPairGroup;
  const int dims = nn::MinibatchDiscrimination::kMaxPairDims;
  for (const MinibatchShape s : {MinibatchShape{33, 5, 3, 2, 33}, MinibatchShape{21, 7, 19, 5, 7},
                                 MinibatchShape{32, 40, 300, 5}, MinibatchShape{640, 63, 32, 5, 20},
                                 MinibatchShape{max, 9, 17, 1}, MinibatchShape{2 * max, 9, 5, dims, 2}}) {
    SCOPED_TRACE("N " + std::to_string(s.N) + ", groups " + std::to_string(s.groups));
    const auto W = mbd_weight(s, 22), x = reference::minibatch_inputs(s, W, 21);
    const auto dout = random_values(size_t(s.N) * (s.A + s.K), 23);
    std::vector<float> got[2][3];
    for (int pairs = 0; pairs < 2; ++pairs) {
      nn::MinibatchDiscrimination mbd(ctx, "minibatch", s.A, s.K, s.C);
      mbd.pairs = pairs == 1;
      mbd.weight.value.upload(to_float(W));
      GuardedBuffer x_dev(ctx, x), out(ctx, size_t(s.N) * (s.A + s.K)), dout_dev(ctx, dout),
          dx(ctx, size_t(s.N) * s.A);
      mbd.forward(*x_dev, s.N, *out, s.groups);
      mbd.backward(*dout_dev, dx.get());
      got[pairs][0] = out.download();
      got[pairs][1] = dx.download();
      got[pairs][2] = mbd.weight.grad.download();
    }
    EXPECT_EQ(got[1][0], got[0][0]) << "out";
    EXPECT_EQ(got[1][1], got[0][1]) << "dx";
    EXPECT_EQ(got[1][2], got[0][2]) << "dW";
  }
}

}  // namespace
}  // namespace gesturecl
