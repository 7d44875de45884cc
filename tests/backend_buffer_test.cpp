// Device buffers: round trips of 1, 7 and 1025 floats, offsets, fill, and range errors.
#include <gtest/gtest.h>

#include <vector>

#include "backend/buffer.hpp"
#include "tests/test_context.hpp"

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
}  // namespace gesturecl
