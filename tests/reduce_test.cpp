// Deterministic reductions (nn/ops/reduce.hpp, kernels/reduce.cl): sums against a double reference,
// the same bits on every rerun, means with a device divisor, squared sums, and the accuracy of
// a discriminator's outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "nn/ops/reduce.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"

namespace gesturecl {
namespace {

using namespace testing;

class ReduceSweep : public ::testing::TestWithParam<int> {};

TEST_P(ReduceSweep, SumMatchesReferenceAndRepeatsBitForBit) {
  Context& ctx = test_context();
  const int n = GetParam();
  const auto x = random_values(n, 1);
  Buffer<float> x_dev(ctx, to_float(x)), out(ctx, 3);
  nn::Reduce reduce(ctx);
  reduce.sum(out, 0, x_dev, n);
  reduce.sum(out, 1, x_dev, n, 0.5f, nullptr, false, /*square=*/true);
  double s = 0, abs_sum = 0, sq = 0;
  for (double v : x) {
    s += v;
    abs_sum += std::fabs(v);
    sq += v * v;
  }
  const std::vector<float> got = out.download();
  // A chunk of c values then P partial sums: at most c + P roundings of a sum bounded by the
  // sum of magnitudes (float epsilon 6e-8).
  const int chunk = (n + nn::Reduce::kMaxChunks - 1) / nn::Reduce::kMaxChunks;
  const double bound = (chunk + nn::Reduce::chunks(n) + 2) * 6e-8;
  EXPECT_NEAR(got[0], s, bound * abs_sum);
  EXPECT_NEAR(got[1], 0.5 * sq, bound * 0.5 * sq);
  for (int rerun = 0; rerun < 3; ++rerun) {
    reduce.sum(out, 2, x_dev, n);
    const float again = out.download()[2];
    EXPECT_EQ(std::memcmp(&again, &got[0], sizeof(float)), 0) << "rerun " << rerun;
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, ReduceSweep, ::testing::Values(1, 7, 257, 6400, 100003));

TEST(Reduce, ChunkingDependsOnTheSizeOnly) {
  EXPECT_EQ(nn::Reduce::chunks(1), 1);
  EXPECT_EQ(nn::Reduce::chunks(256), 256);
  EXPECT_LE(nn::Reduce::chunks(100003), nn::Reduce::kMaxChunks);
}

TEST(Reduce, MeanWithDeviceDivisorAndAccumulate) {
  Context& ctx = test_context();
  Buffer<float> x(ctx, std::vector<float>{1, 2, 3, 4}), d(ctx, std::vector<float>{4}), out(ctx, std::vector<float>{10});
  nn::Reduce reduce(ctx);
  reduce.sum(out, 0, x, 4, 1.0f, &d, /*accumulate=*/true);
  EXPECT_EQ(out.download()[0], 12.5f);  // 10 + 10 / 4
  Buffer<float> zero(ctx, std::vector<float>{0});
  reduce.sum(out, 0, x, 4, 1.0f, &zero);
  EXPECT_EQ(out.download()[0], 0.0f);  // a zero divisor gives 0, not Inf
}

TEST(Reduce, BinaryAccuracyOfDiscriminatorOutputs) {
  Context& ctx = test_context();
  Buffer<float> logits(ctx, std::vector<float>{2.0f, -1.0f, 0.5f, -3.0f, 0.0f}), out(ctx, 2);
  nn::Reduce reduce(ctx);
  reduce.binary_accuracy(out, 0, logits, 5, 1.0f);
  reduce.binary_accuracy(out, 1, logits, 5, 0.0f);
  const auto acc = out.download();
  EXPECT_FLOAT_EQ(acc[0], 2.0f / 5);  // 2.0 and 0.5 say "real"
  EXPECT_FLOAT_EQ(acc[1], 3.0f / 5);  // -1, -3 and 0 say "fake"
}

}  // namespace
}  // namespace gesturecl
