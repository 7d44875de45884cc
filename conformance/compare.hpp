// Device values against reference values, the one rule both the test suites
// (tests/tolerance.hpp) and `gesturecl conformance` use. A device value g matches a reference
// value w when
//   |g - w| <= abs + rel * |w|
// (absolute near zero, relative elsewhere), and g is finite.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace gesturecl {

struct Tolerance {
  double abs;
  double rel;
};

// Float32 kernels against double references with O(100)-term dot products.
constexpr Tolerance kFloatTolerance{2e-5, 1e-4};

struct Comparison {
  std::size_t count = 0;         // values compared
  std::size_t bad = 0;           // values outside the tolerance (or not finite)
  bool size_mismatch = false;    // got and want differ in length (then nothing is compared)
  std::size_t got_size = 0, want_size = 0;
  double worst_error = 0.0;      // largest finite |g - w|
  double worst_ratio = 0.0;      // largest |g - w| / (abs + rel |w|): <= 1 everywhere passes
  std::size_t first_bad = 0;     // index of the first bad value
  double first_got = 0.0, first_want = 0.0;
  std::string first_lines;       // the first few bad values, one "[i] got g, expected w" a line
  bool ok() const { return !size_mismatch && bad == 0; }
  // "C: 4 of 100 values outside |g-w| <= ... (largest error ...)\n  [94] got ..., expected ..."
  std::string describe(const std::string& what, Tolerance tol) const;
};

Comparison compare(const std::vector<float>& got, const std::vector<double>& want, Tolerance tol);
Comparison compare(const std::vector<double>& got, const std::vector<double>& want, Tolerance tol);

}  // namespace gesturecl
