// Batch normalisation (nn/layers/batchnorm.hpp, kernels/batchnorm.cl) in training and inference mode:
// the reference backward against finite differences, and the device against the reference,
// forward, backward and the running statistics.
#include <gtest/gtest.h>

#include "nn/layers/batchnorm.hpp"
#include "conformance/reference/batchnorm.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl {
namespace {

using namespace testing;
constexpr double kEps = 1e-3, kMomentum = 0.99;

TEST(BatchNorm, ReferenceBackwardMatchesFiniteDifferences) {
  const int R = 6, F = 3;
  for (const bool training : {true, false}) {
    SCOPED_TRACE(training ? "training" : "inference");
    std::vector<double> x = random_values(size_t(R) * F, 1), gamma = random_values(F, 2, 0.5, 1.5);
    std::vector<double> beta = random_values(F, 3);
    const reference::BatchNormStats fixed{random_values(F, 4), random_values(F, 5, 0.5, 2.0)};
    const auto Rw = random_values(size_t(R) * F, 6);
    const auto stats = [&] { return training ? reference::batch_stats(R, F, x) : fixed; };
    const auto loss = [&] { return dot(reference::batchnorm_forward(R, F, x, gamma, beta, stats(), kEps), Rw); };
    const auto g = reference::batchnorm_backward(R, F, x, gamma, stats(), kEps, Rw, training);
    const Tolerance fd{1e-7, 1e-5};
    EXPECT_TRUE(all_close("dx", g.dx, finite_difference(x, loss), fd));
    EXPECT_TRUE(all_close("dgamma", g.dgamma, finite_difference(gamma, loss), fd));
    EXPECT_TRUE(all_close("dbeta", g.dbeta, finite_difference(beta, loss), fd));
  }
}

struct BnCase {
  std::string name;
  int R, F;
};

class BatchNormSweep : public ::testing::TestWithParam<BnCase> {};

void check_batchnorm(const BnCase& c, bool training, bool backward) {
  Context& ctx = test_context();
  const auto x = random_values(size_t(c.R) * c.F, 21, -2.0, 3.0);
  const auto gamma = random_values(c.F, 22, 0.5, 1.5), beta = random_values(c.F, 23);
  const auto rm = random_values(c.F, 24), rv = random_values(c.F, 25, 0.5, 2.0);
  nn::BatchNorm bn(ctx, "bn", c.F);
  EXPECT_EQ(bn.running_mean_name, "bn.running_mean");
  bn.weight.value.upload(to_float(gamma));
  bn.bias.value.upload(to_float(beta));
  bn.running_mean.upload(to_float(rm));
  bn.running_var.upload(to_float(rv));
  GuardedBuffer x_dev(ctx, x), y(ctx, x.size());
  bn.forward(*x_dev, c.R, *y, training);
  EXPECT_TRUE(y.guards_intact("y"));
  const reference::BatchNormStats stats = training ? reference::batch_stats(c.R, c.F, x)
                                                   : reference::BatchNormStats{rm, rv};
  EXPECT_TRUE(all_close("y", y.download(), reference::batchnorm_forward(c.R, c.F, x, gamma, beta, stats, kEps),
                        {1e-4, 1e-4}));  // x ~ 1: sums of R values before normalising
  std::vector<double> want_rm = rm, want_rv = rv;
  if (training) {
    for (int f = 0; f < c.F; ++f) {
      want_rm[f] = kMomentum * rm[f] + (1 - kMomentum) * stats.mean[f];
      want_rv[f] = kMomentum * rv[f] + (1 - kMomentum) * stats.var[f];
    }
  }
  EXPECT_TRUE(all_close("running_mean", bn.running_mean.download(), want_rm, kFloatTolerance));
  EXPECT_TRUE(all_close("running_var", bn.running_var.download(), want_rv, kFloatTolerance));
  if (!backward) return;

  const auto dy = random_values(x.size(), 26);
  GuardedBuffer dy_dev(ctx, dy), dx(ctx, x.size());
  bn.backward(*dy_dev, dx.get());
  EXPECT_TRUE(dx.guards_intact("dx"));
  const auto g = reference::batchnorm_backward(c.R, c.F, x, gamma, stats, kEps, dy, training);
  const Tolerance tol{3e-5 * std::sqrt(double(c.R)), 2e-4};  // sums over R rows
  EXPECT_TRUE(all_close("dx", dx.download(), g.dx, tol));
  EXPECT_TRUE(all_close("dgamma", bn.weight.grad.download(), g.dgamma, tol));
  EXPECT_TRUE(all_close("dbeta", bn.bias.grad.download(), g.dbeta, tol));
}

TEST_P(BatchNormSweep, TrainingForwardMatchesReference) { check_batchnorm(GetParam(), true, false); }
TEST_P(BatchNormSweep, TrainingBackwardMatchesReference) { check_batchnorm(GetParam(), true, true); }
TEST_P(BatchNormSweep, InferenceForwardMatchesReference) { check_batchnorm(GetParam(), false, false); }
TEST_P(BatchNormSweep, InferenceBackwardMatchesReference) { check_batchnorm(GetParam(), false, true); }
INSTANTIATE_TEST_SUITE_P(Shapes, BatchNormSweep,
                         ::testing::Values(BnCase{"R1_F1", 1, 1}, BnCase{"R3_F7", 3, 7},
                                           BnCase{"R33_F3", 33, 3}, BnCase{"R93_F257", 93, 257},
                                           BnCase{"R257_F33", 257, 33}, BnCase{"R5_F16", 5, 16},
                                           BnCase{"R7_F48", 7, 48},
                                           BnCase{"paper_R6400_F256", 6400, 256}),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace gesturecl
