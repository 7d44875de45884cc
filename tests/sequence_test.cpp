// Sequence helpers (nn/ops/sequence_ops.hpp, kernels/sequence.cl): each backward of the reference
// against finite differences of its forward, and the device forward and backward against the
// reference: frame offsets, the 21 -> 16 joint subset, time reversal, concatenation, last step.
#include <gtest/gtest.h>

#include "nn/ops/sequence_ops.hpp"
#include "conformance/reference/sequence.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl {
namespace {

using namespace testing;
const Tolerance kExact{0, 0};      // copies and single subtractions of float inputs
const Tolerance kFd{1e-8, 1e-7};   // linear maps: central differences are exact up to rounding

// The x, y, z columns of 16 of 21 joints (the arm and hand joints; an illustrative subset).
std::vector<int> arm_columns() {
  std::vector<int> cols;
  for (int joint = 5; joint < 21; ++joint)
    for (int c = 0; c < 3; ++c) cols.push_back(3 * joint + c);
  return cols;
}

TEST(SequenceOps, ReferenceBackwardsMatchFiniteDifferences) {
  const int T = 4, BF = 6, R = 5;
  std::vector<double> x = random_values(size_t(T) * BF, 1);
  const auto dy = random_values(size_t(T) * BF, 2);
  EXPECT_TRUE(all_close("offsets", reference::frame_offsets_backward(T, BF, dy),
                        finite_difference(x, [&] { return dot(reference::frame_offsets(T, BF, x), dy); }), kFd));
  EXPECT_TRUE(all_close("reverse", reference::reverse_time(T, BF, dy),
                        finite_difference(x, [&] { return dot(reference::reverse_time(T, BF, x), dy); }), kFd));
  const std::vector<double> d_step(dy.begin(), dy.begin() + BF);
  EXPECT_TRUE(all_close("select", reference::select_step_backward(T - 1, T, BF, d_step),
                        finite_difference(x, [&] { return dot(reference::select_step(T - 1, BF, x), d_step); }), kFd));
  const std::vector<int> index{4, 1, 1, 0};  // a repeated column gets both gradients
  std::vector<double> m = random_values(size_t(R) * 5, 3);
  const auto dg = random_values(size_t(R) * index.size(), 4);
  EXPECT_TRUE(all_close("scatter", reference::scatter_columns(R, 5, index, dg),
                        finite_difference(m, [&] { return dot(reference::gather_columns(R, 5, index, m), dg); }), kFd));
}

class SequenceTest : public ::testing::TestWithParam<std::tuple<int, int, int>> {
 protected:
  Context& ctx = test_context();
  nn::SequenceOps ops{ctx};
};

TEST_P(SequenceTest, FrameOffsetsForwardAndBackward) {
  const auto [T, B, F] = GetParam();
  const int BF = B * F;
  const auto x = random_values(size_t(T) * BF, 11), dy = random_values(size_t(T) * BF, 12);
  GuardedBuffer x_dev(ctx, x), out(ctx, x.size()), dy_dev(ctx, dy), dx(ctx, x.size());
  ops.frame_offsets(*out, *x_dev, T, BF);
  ops.frame_offsets_backward(*dx, *dy_dev, T, BF);
  EXPECT_TRUE(all_close("offsets", out.download(), reference::frame_offsets(T, BF, x), {3e-7, 0}));  // one float subtraction of values in [-1, 1]
  EXPECT_TRUE(all_close("d offsets", dx.download(), reference::frame_offsets_backward(T, BF, dy), {3e-7, 0}));  // one float subtraction of values in [-1, 1]
  EXPECT_TRUE(out.guards_intact("out"));
  EXPECT_TRUE(dx.guards_intact("dx"));
}

TEST_P(SequenceTest, ReverseTimeAndSelectStepForwardAndBackward) {
  const auto [T, B, F] = GetParam();
  const int BF = B * F;
  const auto x = random_values(size_t(T) * BF, 13), dy = random_values(size_t(BF), 14);
  GuardedBuffer x_dev(ctx, x), rev(ctx, x.size()), last(ctx, BF), dy_dev(ctx, dy), dx(ctx, x.size());
  ops.reverse_time(*rev, *x_dev, T, BF);
  ops.select_step(*last, *x_dev, T - 1, BF);
  ops.select_step_backward(*dx, *dy_dev, T - 1, T, BF);
  EXPECT_TRUE(all_close("reverse", rev.download(), reference::reverse_time(T, BF, x), kExact));
  EXPECT_TRUE(all_close("last step", last.download(), reference::select_step(T - 1, BF, x), kExact));
  EXPECT_TRUE(all_close("d last step", dx.download(), reference::select_step_backward(T - 1, T, BF, dy), kExact));
  EXPECT_TRUE(rev.guards_intact("reverse"));
  EXPECT_TRUE(last.guards_intact("last"));
  EXPECT_TRUE(dx.guards_intact("dx"));
}

TEST_P(SequenceTest, JointSubsetGatherAndScatter) {
  const auto [T, B, F] = GetParam();
  (void)F;
  const int R = T * B, F_in = 63;
  const std::vector<int> index = arm_columns();
  const int F_out = static_cast<int>(index.size());
  const auto x = random_values(size_t(R) * F_in, 15), dy = random_values(size_t(R) * F_out, 16);
  GuardedBuffer x_dev(ctx, x), out(ctx, size_t(R) * F_out), dy_dev(ctx, dy), dx(ctx, x.size());
  Buffer<int> index_dev(ctx, index);
  ops.gather_columns(*out, *x_dev, index_dev, R, F_in, F_out);
  ops.scatter_columns(*dx, *dy_dev, index_dev, R, F_in, F_out);
  EXPECT_TRUE(all_close("gather", out.download(), reference::gather_columns(R, F_in, index, x), kExact));
  EXPECT_TRUE(all_close("scatter", dx.download(), reference::scatter_columns(R, F_in, index, dy), kExact));
  EXPECT_TRUE(out.guards_intact("gather"));
  EXPECT_TRUE(dx.guards_intact("scatter"));
}

TEST_P(SequenceTest, ConcatAlongFeaturesForwardAndBackward) {
  const auto [T, B, F] = GetParam();
  const int R = T * B, Fa = F, Fb = 1;  // e.g. class probabilities + F0
  const auto a = random_values(size_t(R) * Fa, 17), b = random_values(size_t(R), 18);
  const auto dout = random_values(size_t(R) * (Fa + Fb), 19);
  GuardedBuffer a_dev(ctx, a), b_dev(ctx, b), out(ctx, dout.size()), dout_dev(ctx, dout);
  GuardedBuffer da(ctx, a.size()), db(ctx, b.size());
  ops.concat(*out, *a_dev, Fa, *b_dev, Fb, R);
  ops.concat_backward(da.get(), db.get(), *dout_dev, Fa, Fb, R);
  std::vector<double> want(dout.size()), want_da(a.size()), want_db(b.size());
  for (int r = 0; r < R; ++r) {
    for (int f = 0; f < Fa; ++f) {
      want[r * (Fa + 1) + f] = a[r * Fa + f];
      want_da[r * Fa + f] = dout[r * (Fa + 1) + f];
    }
    want[r * (Fa + 1) + Fa] = b[r];
    want_db[r] = dout[r * (Fa + 1) + Fa];
  }
  EXPECT_TRUE(all_close("concat", out.download(), want, kExact));
  EXPECT_TRUE(all_close("d a", da.download(), want_da, kExact));
  EXPECT_TRUE(all_close("d b", db.download(), want_db, kExact));
  EXPECT_TRUE(out.guards_intact("out"));
  EXPECT_TRUE(da.guards_intact("da"));
  EXPECT_TRUE(db.guards_intact("db"));
}

// (T, B, F) -> (B, T, F) for the minibatch discriminator; its backward is the swap back.
TEST_P(SequenceTest, SwapLeadingAxesForwardAndBackward) {
  const auto [T, B, F] = GetParam();
  const auto x = random_values(size_t(T) * B * F, 20), dy = random_values(x.size(), 21);
  GuardedBuffer x_dev(ctx, x), out(ctx, x.size()), dy_dev(ctx, dy), dx(ctx, x.size());
  ops.swap_leading_axes(*out, *x_dev, T, B, F);
  ops.swap_leading_axes(*dx, *dy_dev, B, T, F);
  EXPECT_TRUE(all_close("swap", out.download(), reference::swap_leading_axes(T, B, F, x), kExact));
  // The backward of a permutation is its inverse: dx = the swap of dy from (B, T, F).
  EXPECT_TRUE(all_close("d swap", dx.download(), reference::swap_leading_axes(B, T, F, dy), kExact));
  EXPECT_TRUE(all_close("swap twice", reference::swap_leading_axes(B, T, F, reference::swap_leading_axes(T, B, F, x)), x, kExact));
  EXPECT_TRUE(out.guards_intact("out"));
  EXPECT_TRUE(dx.guards_intact("dx"));
}

// De-normalising motion per feature (the finger penalty's units), written and accumulated.
TEST_P(SequenceTest, ScaleColumnsWrittenAndAdded) {
  const auto [T, B, F] = GetParam();
  const int R = T * B;
  const auto x = random_values(size_t(R) * F, 22), scale = random_values(size_t(F), 23, 0.5, 2.0);
  const auto base = random_values(x.size(), 24);
  GuardedBuffer x_dev(ctx, x), out(ctx, x.size()), acc(ctx, base);
  Buffer<float> scale_dev(ctx, to_float(scale));
  ops.scale_columns(*out, *x_dev, scale_dev, R, F);
  ops.scale_columns(*acc, *x_dev, scale_dev, R, F, true);
  const auto want = reference::scale_columns(R, F, scale, x);
  std::vector<double> want_acc(want.size());
  for (size_t i = 0; i < want.size(); ++i) want_acc[i] = double(float(base[i])) + want[i];
  EXPECT_TRUE(all_close("scale", out.download(), want, {1e-7, 1e-6}));  // one float product
  EXPECT_TRUE(all_close("scale added", acc.download(), want_acc, {1e-6, 1e-6}));  // and one sum
  EXPECT_TRUE(out.guards_intact("out"));
  EXPECT_TRUE(acc.guards_intact("acc"));
}

INSTANTIATE_TEST_SUITE_P(Shapes, SequenceTest,
                         ::testing::Values(std::tuple{1, 1, 1}, std::tuple{3, 7, 3},
                                           std::tuple{33, 3, 7}, std::tuple{100, 64, 48}),
                         [](const auto& info) {
                           return "T" + std::to_string(std::get<0>(info.param)) + "_B" +
                                  std::to_string(std::get<1>(info.param)) + "_F" +
                                  std::to_string(std::get<2>(info.param));
                         });

}  // namespace
}  // namespace gesturecl
