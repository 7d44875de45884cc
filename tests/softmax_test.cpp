// Softmax over classes per frame (nn/layers/softmax.hpp, kernels/softmax.cl): the reference backward
// against finite differences, and the device against the reference, forward and backward.
#include <gtest/gtest.h>

#include "nn/layers/softmax.hpp"
#include "conformance/reference/softmax.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl {
namespace {

using namespace testing;

TEST(Softmax, ReferenceBackwardMatchesFiniteDifferences) {
  const int rows = 5, C = 4;
  std::vector<double> x = random_values(size_t(rows) * C, 1, -3, 3);
  const auto R = random_values(size_t(rows) * C, 2);
  const auto loss = [&] { return dot(reference::softmax_forward(rows, C, x), R); };
  const auto dx = reference::softmax_backward(rows, C, reference::softmax_forward(rows, C, x), R);
  EXPECT_TRUE(all_close("dx", dx, finite_difference(x, loss), {1e-8, 1e-6}));
}


class SoftmaxSweep : public ::testing::TestWithParam<std::pair<int, int>> {};

void check_softmax(int rows, int C, bool backward) {
  Context& ctx = test_context();
  // Large logits on purpose: the max subtraction keeps exp finite.
  const auto x = random_values(size_t(rows) * C, 3, -40, 40), dy = random_values(size_t(rows) * C, 4);
  GuardedBuffer x_dev(ctx, x), y(ctx, x.size()), dy_dev(ctx, dy), dx(ctx, x.size());
  nn::Softmax softmax(ctx);
  softmax.forward(*x_dev, rows, C, *y);
  softmax.backward(*dy_dev, *dx);
  EXPECT_TRUE(y.guards_intact("y"));
  EXPECT_TRUE(dx.guards_intact("dx"));
  const auto want_y = reference::softmax_forward(rows, C, x);
  EXPECT_TRUE(all_close("y", y.download(), want_y, kFloatTolerance));
  if (backward) {
    EXPECT_TRUE(all_close("dx", dx.download(), reference::softmax_backward(rows, C, want_y, dy), kFloatTolerance));
  }
}

TEST_P(SoftmaxSweep, ForwardMatchesReference) { check_softmax(GetParam().first, GetParam().second, false); }
TEST_P(SoftmaxSweep, BackwardMatchesReference) { check_softmax(GetParam().first, GetParam().second, true); }

INSTANTIATE_TEST_SUITE_P(Shapes, SoftmaxSweep,
                         ::testing::Values(std::pair{1, 1}, std::pair{3, 4}, std::pair{7, 6},
                                           std::pair{6400, 4}, std::pair{93, 257}),
                         [](const auto& info) {
                           return "rows" + std::to_string(info.param.first) + "_C" + std::to_string(info.param.second);
                         });

}  // namespace
}  // namespace gesturecl
