// Device buffers: round trips of 1, 7 and 1025 floats, offsets, fill, and range errors.
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "backend/buffer.hpp"
#include "tests/test_context.hpp"
#include "tests/test_files.hpp"

namespace gesturecl {
namespace {

using testing::test_context;

class BufferRoundTrip : public ::testing::TestWithParam<size_t> {};

TEST_P(BufferRoundTrip, UploadThenDownloadGivesTheSameBits) {
  const size_t n = GetParam();
  std::vector<float> values(n);
  for (size_t i = 0; i < n; ++i) values[i] = 1.0f / static_cast<float>(i + 3) - 0.125f * i;
  Buffer<float> buffer(test_context(), values);
  EXPECT_EQ(buffer.size(), n);
  EXPECT_EQ(buffer.bytes(), n * sizeof(float));
  EXPECT_EQ(buffer.download(), values);
}

INSTANTIATE_TEST_SUITE_P(Sizes, BufferRoundTrip, ::testing::Values(1, 7, 1025));

TEST(Buffer, OffsetsAndFill) {
  Buffer<float> buffer(test_context(), 7);
  buffer.fill(2.5f);
  const std::vector<float> middle{1.0f, -1.0f, 3.0f};
  buffer.upload(middle, 2);
  EXPECT_EQ(buffer.download(), (std::vector<float>{2.5f, 2.5f, 1.0f, -1.0f, 3.0f, 2.5f, 2.5f}));
  std::vector<float> part(2);
  buffer.download(part.data(), 2, 3);
  EXPECT_EQ(part, (std::vector<float>{-1.0f, 3.0f}));
}

TEST(Buffer, IntegerBuffers) {
  const std::vector<int> labels{0, 3, -1, 5};
  Buffer<int> buffer(test_context(), labels);
  EXPECT_EQ(buffer.download(), labels);
}

TEST(Buffer, OutOfRangeTransfersAndEmptyBuffersAreRefused) {
  Buffer<float> buffer(test_context(), 4);
  const std::vector<float> five(5, 1.0f);
  EXPECT_THROW(buffer.upload(five), BackendError);
  std::vector<float> out(2);
  EXPECT_THROW(buffer.download(out.data(), 2, 3), BackendError);
  EXPECT_THROW(Buffer<float>(test_context(), 0), BackendError);
}

}  // namespace
TEST(Buffer, ABufferLargerThanTheDevicesLargestAllocationIsRefusedBeforeAllocating) {
  Context& ctx = test_context();
  const std::size_t count = std::size_t(std::numeric_limits<int>::max());  // 16 GiB of doubles
  if (std::uint64_t(count) * 8 <= ctx.device().max_alloc_bytes) GTEST_SKIP() << "the device allocates 16 GiB at once";
  const std::uint64_t before = ctx.allocated_bytes();
  testing::expect_refusal<BackendError>([&] { Buffer<double> b(ctx, count); }, {"largest allocation", "CL_DEVICE_MAX_MEM_ALLOC_SIZE"});
  EXPECT_EQ(ctx.allocated_bytes(), before);
  {
    Buffer<float> b(ctx, 1000);
    EXPECT_EQ(ctx.allocated_bytes(), before + 4000);
    Buffer<float> copy = b;  // a second handle to the same memory counts nothing more
    EXPECT_EQ(ctx.allocated_bytes(), before + 4000);
  }
  EXPECT_EQ(ctx.allocated_bytes(), before);
  testing::expect_refusal<BackendError>([&] { Buffer<float> b(ctx, std::size_t(1) << 31); }, {"2^31 - 1"});
}

}  // namespace gesturecl
