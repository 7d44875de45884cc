// Helpers for device-vs-reference tests: deterministic random data, float/double conversion,
// guarded device buffers, and central finite differences.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "backend/buffer.hpp"
#include "conformance/random.hpp"

namespace gesturecl::testing {

using gesturecl::random_values;
using gesturecl::to_double;
using gesturecl::to_float;

// A device buffer with guard regions before and after it: the data is a sub-buffer of a larger
// buffer whose guards hold a sentinel bit pattern. guards_intact() says whether anything wrote
// outside the data (an out-of-bounds write of a kernel).
// On oclgrind the data is a plain buffer without guards: oclgrind reports every out-of-bounds
// access itself, and its uninitialised-value tracking mislocates writes made through
// sub-buffers (it then reports reads of properly written data).
class GuardedBuffer {
 public:
  GuardedBuffer(Context& ctx, size_t n) : n_(n) {
    if (ctx.device().platform_name == "Oclgrind") {
      data_ = Buffer<float>(ctx, n);
      return;
    }
    // The front guard is a whole number of CL_DEVICE_MEM_BASE_ADDR_ALIGN units (sub-buffer rule).
    const size_t align_floats = std::max<size_t>(ctx.device().mem_base_addr_align_bits / 32, 1);
    guard_ = ((kMinGuard + align_floats - 1) / align_floats) * align_floats;
    parent_ = Buffer<float>(ctx, guard_ + n + guard_);
    parent_.upload(std::vector<float>(parent_.size(), sentinel()));
    data_ = Buffer<float>::sub_buffer(parent_, guard_, n);
  }
  GuardedBuffer(Context& ctx, const std::vector<double>& values) : GuardedBuffer(ctx, values.size()) {
    data_.upload(to_float(values));
  }
  Buffer<float>& operator*() { return data_; }
  Buffer<float>* operator->() { return &data_; }
  Buffer<float>* get() { return &data_; }
  std::vector<float> download() const { return data_.download(); }

  ::testing::AssertionResult guards_intact(const std::string& what) const {
    if (parent_.empty()) return ::testing::AssertionSuccess();  // oclgrind checks bounds itself
    const std::vector<float> all = parent_.download();
    for (size_t i = 0; i < all.size(); ++i) {
      if (i >= guard_ && i < guard_ + n_) continue;
      std::uint32_t bits;
      std::memcpy(&bits, &all[i], 4);
      if (bits != kSentinelBits) {
        const long pos = i < guard_ ? -static_cast<long>(guard_ - i) : static_cast<long>(i - guard_ - n_);
        return ::testing::AssertionFailure()
               << what << ": guard overwritten " << (i < guard_ ? "before" : "after")
               << " the data (element " << pos << " from its edge)";
      }
    }
    return ::testing::AssertionSuccess();
  }

 private:
  static constexpr size_t kMinGuard = 64;
  static constexpr std::uint32_t kSentinelBits = 0x7fc0dead;  // a NaN no kernel produces
  static float sentinel() {
    float f;
    std::memcpy(&f, &kSentinelBits, 4);
    return f;
  }
  size_t n_, guard_ = 0;
  Buffer<float> parent_, data_;
};

// Central differences of a scalar function of a vector: d f / d v[i] ~ (f(v+h) - f(v-h)) / 2h.
inline std::vector<double> finite_difference(std::vector<double>& v,
                                             const std::function<double()>& f, double h = 1e-6) {
  std::vector<double> grad(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    const double keep = v[i];
    v[i] = keep + h;
    const double up = f();
    v[i] = keep - h;
    const double down = f();
    v[i] = keep;
    grad[i] = (up - down) / (2 * h);
  }
  return grad;
}

// sum_i a[i] * w[i]: the scalar loss the gradient checks differentiate.
inline double dot(const std::vector<double>& a, const std::vector<double>& w) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * w[i];
  return s;
}

}  // namespace gesturecl::testing
