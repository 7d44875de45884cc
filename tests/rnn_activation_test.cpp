// The gates' activations of kernels/rnn.cl (rnn_exp, rnn_sigmoid, rnn_tanh: the polynomial exp
// that the LSTM and GRU kernels use instead of the OpenCL library's) against libm in double,
// through the rnn_activations test kernel: the error bounds the comment in rnn.cl states, the
// clamped tails, saturation, and NaN passing through.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "backend/buffer.hpp"
#include "backend/kernel.hpp"
#include "tests/test_context.hpp"

namespace gesturecl {
namespace {

struct Activations {
  std::vector<float> exp, sigmoid, tanh;
};

Activations on_device(const std::vector<float>& x) {
  Context& ctx = testing::test_context();
  const int n = static_cast<int>(x.size());
  Buffer<float> in(ctx, x), out(ctx, 3 * x.size());
  Kernel k(ctx, {"rnn.cl"}, "rnn_activations");
  k.args(out, in, n).launch(x.size(), 64);
  const std::vector<float> all = out.download();
  return {{all.begin(), all.begin() + n}, {all.begin() + n, all.begin() + 2 * n}, {all.begin() + 2 * n, all.end()}};
}

// -100 .. 100 in steps of 1/64, every point of which is exact in float, and tiny magnitudes.
std::vector<float> sweep() {
  std::vector<float> x;
  for (int i = -6400; i <= 6400; ++i) x.push_back(static_cast<float>(i) / 64.0f);
  for (float t = 1e-30f; t < 1e-2f; t *= 3.7f) {
    x.push_back(t);
    x.push_back(-t);
  }
  return x;
}

TEST(RnnActivations, ExpIsWithinAFewUlpWhereFloatHoldsIt) {
  const std::vector<float> x = sweep();
  const Activations a = on_device(x);
  for (size_t i = 0; i < x.size(); ++i) {
    const double want = std::exp(double(x[i]));
    if (std::fabs(x[i]) <= 87.0f) {
      EXPECT_NEAR(a.exp[i] / want, 1.0, 4e-7) << "exp(" << x[i] << ")";
    } else if (x[i] > 0) {  // clamped at 2^126.5: finite, never inf
      EXPECT_TRUE(std::isfinite(a.exp[i])) << x[i];
      EXPECT_GT(a.exp[i], 1e37f) << x[i];
    } else {
      EXPECT_LT(a.exp[i], 2e-38f) << x[i];
      EXPECT_GE(a.exp[i], 0.0f) << x[i];
    }
  }
}

TEST(RnnActivations, SigmoidAndTanhMatchLibm) {
  const std::vector<float> x = sweep();
  const Activations a = on_device(x);
  for (size_t i = 0; i < x.size(); ++i) {
    const double v = x[i];
    const double sigmoid = 1.0 / (1.0 + std::exp(-v)), tanh = std::tanh(v);
    EXPECT_NEAR(a.sigmoid[i], sigmoid, 2e-7) << "sigmoid(" << v << ")";
    if (v >= -80.0) {
      EXPECT_NEAR(a.sigmoid[i] / sigmoid, 1.0, 1e-6) << "sigmoid(" << v << ")";
    }
    EXPECT_NEAR(a.tanh[i], tanh, 3e-7) << "tanh(" << v << ")";
    EXPECT_GE(a.sigmoid[i], 0.0f);
    EXPECT_LE(a.sigmoid[i], 1.0f);
    EXPECT_LE(std::fabs(a.tanh[i]), 1.0f);
  }
}

TEST(RnnActivations, SaturateAtTheEndsAndPassNaN) {
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const Activations a = on_device({inf, -inf, nan, 30.0f, -30.0f, 0.0f});
  EXPECT_EQ(a.sigmoid[0], 1.0f);
  EXPECT_LT(a.sigmoid[1], 1e-37f);
  EXPECT_EQ(a.tanh[0], 1.0f);
  EXPECT_EQ(a.tanh[1], -1.0f);
  EXPECT_TRUE(std::isnan(a.exp[2]));
  EXPECT_TRUE(std::isnan(a.sigmoid[2]));
  EXPECT_TRUE(std::isnan(a.tanh[2]));
  EXPECT_EQ(a.tanh[3], 1.0f);
  EXPECT_EQ(a.tanh[4], -1.0f);
  EXPECT_EQ(a.exp[5], 1.0f);
  EXPECT_EQ(a.sigmoid[5], 0.5f);
  EXPECT_EQ(a.tanh[5], 0.0f);
}

}  // namespace
}  // namespace gesturecl
