// Philox-4x32-10 and dropout masks (kernels/philox.cl, kernels/dropout.cl, nn/layers/dropout.hpp):
// the generator against the published known-answer vectors, device against host bit for bit,
// masks independent of the work-group size and reproducible from the key, the drop rate, and
// the masked product forward and backward.
#include <gtest/gtest.h>

#include <cmath>

#include "backend/kernel.hpp"
#include "nn/layers/dropout.hpp"
#include "conformance/reference/philox.hpp"
#include "tests/test_context.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl {
namespace {

using namespace testing;

// Known-answer vectors of Random123 (kat_vectors): counter, key -> output.
struct Kat {
  reference::Philox4 counter;
  std::array<std::uint32_t, 2> key;
  reference::Philox4 expected;
};
const Kat kKats[] = {
    {{0, 0, 0, 0}, {0, 0}, {0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}},
    {{0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff}, {0xffffffff, 0xffffffff},
     {0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}},
    {{0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, {0xa4093822, 0x299f31d0},
     {0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}},
};

TEST(Philox, ReferenceMatchesKnownAnswers) {
  for (const Kat& k : kKats) EXPECT_EQ(reference::philox4x32_10(k.counter, k.key), k.expected);
}

TEST(Philox, DeviceMatchesKnownAnswers) {
  Context& ctx = test_context();
  Kernel words(ctx, {"philox.cl", "dropout.cl"}, "philox_words");
  for (const Kat& k : kKats) {
    Buffer<cl_uint> counters(ctx, std::vector<cl_uint>(k.counter.begin(), k.counter.end()));
    Buffer<cl_uint> out(ctx, 4);
    words.args(out, counters, 1, k.key[0], k.key[1]).launch(1, 1);
    const std::vector<cl_uint> got = out.download();
    EXPECT_EQ(reference::Philox4({got[0], got[1], got[2], got[3]}), k.expected);
  }
}

TEST(Philox, DeviceUniformsEqualTheHostBitForBit) {
  Context& ctx = test_context();
  Kernel uniforms(ctx, {"philox.cl", "dropout.cl"}, "philox_uniforms");
  const int n = 1025;
  const std::uint64_t seed = 0x123456789abcdefULL;
  Buffer<float> out(ctx, n);
  uniforms.args(out, n, cl_uint(seed & 0xffffffffu), cl_uint(seed >> 32), cl_uint(17), cl_uint(3))
      .launch(n, 64);
  const std::vector<float> got = out.download();
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(got[i], reference::philox_uniform(i, 17, 3, seed)) << "i = " << i;
  }
}

TEST(Dropout, MaskIsIndependentOfWorkGroupSizeAndReproducible) {
  Context& ctx = test_context();
  const int n = 3 * 257;
  const nn::RngKey key{42, 9, 4};
  Kernel mask(ctx, {"philox.cl", "dropout.cl"}, "dropout_mask");
  Buffer<float> a(ctx, n), b(ctx, n), c(ctx, n);
  // 64 values a work-item (the last one takes the scalar tail: 771 = 12 * 64 + 3).
  const size_t items = (n + 63) / 64;
  mask.args(a, n, 0.3f, cl_uint(42), cl_uint(0), key.step, key.tensor).launch(items, 1);
  mask.args(b, n, 0.3f, cl_uint(42), cl_uint(0), key.step, key.tensor).launch(items, 16);
  nn::Dropout dropout(ctx);
  dropout.mask(c, n, 0.3f, key);
  EXPECT_EQ(a.download(), b.download());
  EXPECT_EQ(a.download(), c.download());
  Buffer<float> next_step(ctx, n), other_tensor(ctx, n);
  dropout.mask(next_step, n, 0.3f, {42, 10, 4});
  dropout.mask(other_tensor, n, 0.3f, {42, 9, 5});
  EXPECT_NE(a.download(), next_step.download());
  EXPECT_NE(a.download(), other_tensor.download());
}

// The vector path (sixteen counters in a uint16, all four output words) and the scalar tail give
// the values of the host's Philox one at a time, bit for bit: sizes below one work-item's 64,
// a tail, whole work-items.
TEST(Dropout, MaskEqualsTheHostReferenceValueByValue) {
  Context& ctx = test_context();
  nn::Dropout dropout(ctx);
  const std::uint64_t seed = 0xfedcba9876543210ULL;
  const float p = 0.35f;
  for (const int n : {1, 15, 16, 17, 63, 64, 65, 1025, 4096}) {
    Buffer<float> mask(ctx, n);
    dropout.mask(mask, n, p, {seed, 23, 6});
    const std::vector<float> got = mask.download();
    for (int i = 0; i < n; ++i) {
      const float want = reference::philox_uniform(i, 23, 6, seed) < p ? 0.0f : 1.0f / (1.0f - p);
      ASSERT_EQ(got[i], want) << "n = " << n << ", i = " << i;
    }
  }
}

// Elements 16 apart in a block of 64 come from different words of the same Philox call: their
// drops must still be independent. For each lag 16, 32 and 48 the number of elements dropped
// together with the one that lag before them is n p^2, within five standard deviations.
TEST(Dropout, WordsOfOneCounterAreIndependent) {
  Context& ctx = test_context();
  const int n = 64 * 4096;
  const float p = 0.5f;
  nn::Dropout dropout(ctx);
  Buffer<float> mask(ctx, n);
  dropout.mask(mask, n, p, {11, 3, 1});
  const std::vector<float> m = mask.download();
  for (const int lag : {16, 32, 48}) {
    int pairs = 0, both = 0;
    for (int i = 0; i < n; ++i) {
      if (i % 64 + lag >= 64) continue;  // the partner is in the same block (same counters)
      ++pairs;
      if (m[i] == 0.0f && m[i + lag] == 0.0f) ++both;
    }
    const double q = double(p) * p, sigma = std::sqrt(pairs * q * (1 - q));
    EXPECT_NEAR(both, pairs * q, 5 * sigma) << "lag " << lag;
  }
}

TEST(Dropout, DropRateAndScale) {
  Context& ctx = test_context();
  const int n = 200000;
  nn::Dropout dropout(ctx);
  for (const float p : {0.0f, 0.1f, 0.5f, 0.8f}) {
    Buffer<float> mask(ctx, n);
    dropout.mask(mask, n, p, {7, 1, 2});
    int zeros = 0;
    for (const float m : mask.download()) {
      if (m == 0.0f) ++zeros;
      else ASSERT_EQ(m, 1.0f / (1.0f - p));
    }
    const double sigma = std::sqrt(n * p * (1 - p));
    EXPECT_NEAR(zeros, n * p, 5 * sigma + 1) << "p = " << p;
  }
  Buffer<float> mask(ctx, 4);
  EXPECT_THROW(dropout.mask(mask, 4, 1.0f, {}), BackendError);
}

// y = x * m (forward) and dx = dy * m (backward) with the mask repeated over T steps.
TEST(Dropout, ApplySequenceForwardAndBackwardMatchReference) {
  Context& ctx = test_context();
  const int T = 7, BF = 33;
  const auto x = random_values(size_t(T) * BF, 1), dy = random_values(size_t(T) * BF, 2);
  nn::Dropout dropout(ctx);
  Buffer<float> mask(ctx, BF);
  dropout.mask(mask, BF, 0.4f, {3, 4, 5});
  const std::vector<float> m = mask.download();
  GuardedBuffer x_dev(ctx, x), y(ctx, size_t(T) * BF), dy_dev(ctx, dy), dx(ctx, size_t(T) * BF);
  dropout.apply_seq(*y, *x_dev, mask, T, BF);
  dropout.apply_seq(*dx, *dy_dev, mask, T, BF);
  std::vector<double> want_y(x.size()), want_dx(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    want_y[i] = x[i] * m[i % BF];
    want_dx[i] = dy[i] * m[i % BF];
  }
  EXPECT_TRUE(all_close("y", y.download(), want_y, kFloatTolerance));
  EXPECT_TRUE(all_close("dx", dx.download(), want_dx, kFloatTolerance));
  EXPECT_TRUE(y.guards_intact("y"));
  EXPECT_TRUE(dx.guards_intact("dx"));
  // Finite differences of L = sum(y * dy) w.r.t. x give dx (a linear map: exact up to rounding).
  std::vector<double> xv = x;
  const auto loss = [&] {
    double s = 0;
    for (size_t i = 0; i < xv.size(); ++i) s += xv[i] * m[i % BF] * dy[i];
    return s;
  };
  EXPECT_TRUE(all_close("dx (finite differences)", finite_difference(xv, loss), want_dx, {1e-7, 1e-6}));
}

}  // namespace
}  // namespace gesturecl
