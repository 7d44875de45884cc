// Dense layer (nn/layers/dense.hpp, kernels/dense.cl + gemm.cl) with its four activations: the
// reference backward against finite differences, and the device against the reference.
#include <gtest/gtest.h>

#include "nn/layers/dense.hpp"
#include "conformance/reference/dense.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl {
namespace {

using namespace testing;

const char* kActivationNames[] = {"linear", "relu", "sigmoid", "tanh"};

TEST(Dense, ReferenceBackwardMatchesFiniteDifferences) {
  const int N = 4, I = 3, O = 5;
  for (int kind = 0; kind < 4; ++kind) {
    SCOPED_TRACE(kActivationNames[kind]);
    std::vector<double> x = random_values(size_t(N) * I, 1), W = random_values(size_t(O) * I, 2);
    std::vector<double> b = random_values(O, 3);
    const auto R = random_values(size_t(N) * O, 4);
    const auto loss = [&] { return dot(reference::dense_forward(N, I, O, x, W, b, kind), R); };
    const auto y = reference::dense_forward(N, I, O, x, W, b, kind);
    const auto g = reference::dense_backward(N, I, O, x, W, y, R, kind);
    const Tolerance fd{1e-7, 1e-5};  // central differences, h = 1e-6; no pre-activation at 0
    EXPECT_TRUE(all_close("dx", g.dx, finite_difference(x, loss), fd));
    EXPECT_TRUE(all_close("dW", g.dW, finite_difference(W, loss), fd));
    EXPECT_TRUE(all_close("db", g.db, finite_difference(b, loss), fd));
  }
}

struct DenseCase {
  std::string name;
  int N, I, O, kind;
};

std::vector<DenseCase> dense_cases() {
  std::vector<DenseCase> cases;
  const int shapes[][3] = {{1, 1, 1}, {3, 7, 3}, {7, 3, 33}, {33, 93, 7}, {93, 33, 257},
                           {257, 27, 256}, {6400, 27, 256}};  // the last: generator input layer, T*B rows
  for (const auto& s : shapes)
    for (int kind = 0; kind < 4; ++kind)
      cases.push_back({"N" + std::to_string(s[0]) + "_I" + std::to_string(s[1]) + "_O" +
                           std::to_string(s[2]) + "_" + kActivationNames[kind],
                       s[0], s[1], s[2], kind});
  return cases;
}

void check_dense(const DenseCase& c, bool backward) {
  Context& ctx = test_context();
  const auto x = random_values(size_t(c.N) * c.I, 11);
  const double k = 1.0 / std::sqrt(double(c.I));
  const auto W = random_values(size_t(c.O) * c.I, 12, -k, k), b = random_values(c.O, 13, -k, k);
  nn::Dense dense(ctx, "fc", c.I, c.O, static_cast<nn::Activation>(c.kind));
  EXPECT_EQ(dense.weight.name, "fc.weight");
  dense.weight.value.upload(to_float(W));
  dense.bias.value.upload(to_float(b));
  GuardedBuffer x_dev(ctx, x), y(ctx, size_t(c.N) * c.O);
  dense.forward(*x_dev, c.N, *y);
  EXPECT_TRUE(y.guards_intact("y"));
  const auto want = reference::dense_forward(c.N, c.I, c.O, x, W, b, c.kind);
  EXPECT_TRUE(all_close("y", y.download(), want, kFloatTolerance));
  if (!backward) return;
  const auto dy = random_values(size_t(c.N) * c.O, 14);
  GuardedBuffer dy_dev(ctx, dy), dx(ctx, size_t(c.N) * c.I);
  dense.backward(*dy_dev, dx.get());
  EXPECT_TRUE(dx.guards_intact("dx"));
  // Use the device's y for the activation derivative, as the layer does: a relu output that is
  // 0 in float may be a tiny positive in double.
  const auto g = reference::dense_backward(c.N, c.I, c.O, x, W, to_double(y.download()), dy, c.kind);
  const Tolerance tol{2e-5 * std::sqrt(double(c.N)), 2e-4};  // dW and db sum N rows
  EXPECT_TRUE(all_close("dx", dx.download(), g.dx, tol));
  EXPECT_TRUE(all_close("dW", dense.weight.grad.download(), g.dW, tol));
  EXPECT_TRUE(all_close("db", dense.bias.grad.download(), g.db, tol));
}

class DenseSweep : public ::testing::TestWithParam<DenseCase> {};
TEST_P(DenseSweep, ForwardMatchesReference) { check_dense(GetParam(), false); }
TEST_P(DenseSweep, BackwardMatchesReference) { check_dense(GetParam(), true); }
INSTANTIATE_TEST_SUITE_P(Shapes, DenseSweep, ::testing::ValuesIn(dense_cases()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace gesturecl
