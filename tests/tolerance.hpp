// The one tolerance helper of the test suites. A device value g matches a reference value w when
//   |g - w| <= abs + rel * |w|
// (absolute near zero, relative elsewhere), and g is finite. On failure the message names the
// tensor, counts the mismatches and prints the first ones with their index.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace gesturecl::testing {

struct Tolerance {
  double abs;
  double rel;
};

// Float32 kernels against double references with O(100)-term dot products.
constexpr Tolerance kFloatTolerance{2e-5, 1e-4};

::testing::AssertionResult all_close(const std::string& what, const std::vector<float>& got,
                                     const std::vector<double>& want, Tolerance tol);

// The same for two double vectors (reference backward against finite differences).
::testing::AssertionResult all_close(const std::string& what, const std::vector<double>& got,
                                     const std::vector<double>& want, Tolerance tol);

}  // namespace gesturecl::testing
