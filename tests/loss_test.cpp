// Losses (nn/layers/loss.hpp, kernels/loss.cl): each reference gradient against finite differences of
// the reference value, and the device value and gradient against the reference, including
// weighting and accumulation into a shared gradient buffer.
#include <gtest/gtest.h>

#include "nn/layers/loss.hpp"
#include "conformance/reference/loss.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl {
namespace {

using namespace testing;
const Tolerance kFd{1e-8, 1e-6};  // central differences of a smooth loss, h = 1e-6

std::vector<double> constant(size_t n, double v) { return std::vector<double>(n, v); }
double value_of(const Buffer<float>& value, int slot) { return value.download()[slot]; }

TEST(Loss, ReferenceGradientsMatchFiniteDifferences) {
  std::vector<double> z = random_values(7, 1, -4, 4);
  const auto t = random_values(7, 2, 0, 1);
  EXPECT_TRUE(all_close("bce", reference::bce_logits(z, t).grad,
                        finite_difference(z, [&] { return reference::bce_logits(z, t).value; }), kFd));
  std::vector<double> p = random_values(9, 3);
  const auto target = random_values(9, 4);
  EXPECT_TRUE(all_close("mse", reference::mse(p, target).grad,
                        finite_difference(p, [&] { return reference::mse(p, target).value; }), kFd));
  std::vector<double> logits = random_values(5 * 4, 5, -2, 2);
  const std::vector<int> labels{0, 3, -1, 2, 3};
  const std::vector<double> cw{1.0, 2.0, 0.5, 1.5};
  EXPECT_TRUE(all_close("xent", reference::softmax_xent(5, 4, logits, labels, cw).grad,
                        finite_difference(logits, [&] { return reference::softmax_xent(5, 4, logits, labels, cw).value; }), kFd));
  for (const int T : {1, 4}) {
    std::vector<double> x = random_values(size_t(T) * 3 * 2, 6);
    EXPECT_TRUE(all_close("continuity", reference::continuity(T, 3, 2, x).grad,
                          finite_difference(x, [&] { return reference::continuity(T, 3, 2, x).value; }), kFd));
  }
  std::vector<double> x = random_values(3 * 12, 7);
  const auto y = random_values(3 * 12, 8);
  const std::vector<std::pair<int, int>> pairs{{1, 0}, {2, 0}, {3, 2}};
  EXPECT_TRUE(all_close("finger", reference::finger(3, 12, x, y, pairs).grad,
                        finite_difference(x, [&] { return reference::finger(3, 12, x, y, pairs).value; }), kFd));
}

class LossTest : public ::testing::Test {
 protected:
  Context& ctx = test_context();
  nn::Loss loss{ctx};
  Buffer<float> value{ctx, 4};
};

TEST_F(LossTest, BceOnLogitsValueAndGradientMatchReferenceAndStayFinite) {
  const int n = 257;
  const auto z = random_values(n, 11, -8, 8);
  GuardedBuffer z_dev(ctx, z), grad(ctx, n);
  for (const float target : {0.0f, 1.0f, 0.9f}) {
    loss.bce_logits(value, 1, *grad, *z_dev, n, target);
    const auto want = reference::bce_logits(z, constant(n, target));
    EXPECT_NEAR(value_of(value, 1), want.value, 1e-5 * std::max(1.0, want.value));
    EXPECT_TRUE(all_close("dz", grad.download(), want.grad, kFloatTolerance));
    EXPECT_TRUE(grad.guards_intact("dz"));
  }
  // Per-element targets, and logits of +-200 where a naive log(sigmoid) overflows in float.
  const auto t = random_values(n, 12, 0, 1);
  GuardedBuffer t_dev(ctx, t);
  loss.bce_logits(value, 0, *grad, *z_dev, n, 0.0f, t_dev.get());
  EXPECT_NEAR(value_of(value, 0), reference::bce_logits(z, t).value, 1e-5);
  Buffer<float> big(ctx, std::vector<float>{200.0f, -200.0f}), g2(ctx, 2);
  loss.bce_logits(value, 0, g2, big, 2, 0.0f);
  EXPECT_NEAR(value_of(value, 0), 100.0, 1e-3);  // (200 + 0) / 2
  const auto g = g2.download();
  EXPECT_NEAR(g[0], 0.5, 1e-6);
  EXPECT_NEAR(g[1], 0.0, 1e-6);
}

TEST_F(LossTest, MseValueAndWeightedAccumulatedGradientMatchReference) {
  const int n = 6300;
  const auto p = random_values(n, 21), t = random_values(n, 22), start = random_values(n, 23);
  GuardedBuffer p_dev(ctx, p), t_dev(ctx, t), grad(ctx, start);
  loss.mse(value, 2, *grad, *p_dev, *t_dev, n, {0.25f, true});
  const auto want = reference::mse(p, t);
  EXPECT_NEAR(value_of(value, 2), want.value, 1e-5 * want.value);
  std::vector<double> g = start;
  for (int i = 0; i < n; ++i) g[i] += 0.25 * want.grad[i];
  EXPECT_TRUE(all_close("grad += 0.25 dmse", grad.download(), g, kFloatTolerance));
  EXPECT_TRUE(grad.guards_intact("grad"));
}

TEST_F(LossTest, SoftmaxCrossEntropyValueAndGradientMatchReference) {
  const int rows = 100, C = 6;
  const auto z = random_values(size_t(rows) * C, 31, -3, 3);
  std::vector<int> labels(rows);
  for (int r = 0; r < rows; ++r) labels[r] = (r % 7 == 0) ? -1 : (r * 5) % C;
  const std::vector<double> cw{1.0, 0.5, 2.0, 1.0, 3.0, 0.25};
  GuardedBuffer z_dev(ctx, z), grad(ctx, z.size()), cw_dev(ctx, cw);
  Buffer<int> labels_dev(ctx, labels);
  loss.softmax_xent(value, 3, *grad, *z_dev, labels_dev, rows, C, cw_dev.get());
  const auto want = reference::softmax_xent(rows, C, z, labels, cw);
  EXPECT_NEAR(value_of(value, 3), want.value, 1e-5 * want.value);
  EXPECT_TRUE(all_close("dz", grad.download(), want.grad, kFloatTolerance));
  EXPECT_TRUE(grad.guards_intact("dz"));
  // No labelled frame at all: loss and gradient are 0, not NaN.
  Buffer<int> none(ctx, std::vector<int>(rows, -1));
  loss.softmax_xent(value, 3, *grad, *z_dev, none, rows, C, nullptr);
  EXPECT_EQ(value_of(value, 3), 0.0f);
  EXPECT_TRUE(all_close("dz", grad.download(), constant(z.size(), 0.0), {0, 0}));
}

TEST_F(LossTest, ContinuityValueAndGradientMatchReference) {
  for (const auto& [T, B, F] : {std::tuple{100, 7, 63}, std::tuple{1, 3, 5}, std::tuple{5, 1, 3}}) {
    SCOPED_TRACE("T=" + std::to_string(T) + " B=" + std::to_string(B));
    const auto x = random_values(size_t(T) * B * F, 41);
    GuardedBuffer x_dev(ctx, x), grad(ctx, x.size());
    loss.continuity(value, 0, *grad, *x_dev, T, B, F);
    const auto want = reference::continuity(T, B, F, x);
    EXPECT_NEAR(value_of(value, 0), want.value, 1e-5 * std::max(1.0, want.value));
    EXPECT_TRUE(all_close("dx", grad.download(), want.grad, kFloatTolerance));
    EXPECT_TRUE(grad.guards_intact("dx"));
  }
}

TEST_F(LossTest, FingerDistanceValueAndGradientMatchReference) {
  const int R = 300, J3 = 63;
  // The five fingertips of each hand against its wrist (joint numbers as a 21-joint map would
  // give them: wrist 8 with tips 9..13, wrist 16 with tips 17..20 and 15).
  const std::vector<std::pair<int, int>> pairs{{9, 8},   {10, 8},  {11, 8},  {12, 8}, {13, 8},
                                               {15, 16}, {17, 16}, {18, 16}, {19, 16}, {20, 16}};
  std::vector<int> flat;
  for (const auto& [tip, wrist] : pairs) {
    flat.push_back(tip);
    flat.push_back(wrist);
  }
  const auto x = random_values(size_t(R) * J3, 51), y = random_values(size_t(R) * J3, 52);
  GuardedBuffer x_dev(ctx, x), y_dev(ctx, y), grad(ctx, x.size());
  Buffer<int> pairs_dev(ctx, flat);
  loss.finger(value, 1, *grad, *x_dev, *y_dev, R, J3, pairs_dev, static_cast<int>(pairs.size()));
  const auto want = reference::finger(R, J3, x, y, pairs);
  EXPECT_NEAR(value_of(value, 1), want.value, 1e-5 * want.value);
  EXPECT_TRUE(all_close("dx", grad.download(), want.grad, kFloatTolerance));
  EXPECT_TRUE(grad.guards_intact("dx"));
}

}  // namespace
}  // namespace gesturecl
