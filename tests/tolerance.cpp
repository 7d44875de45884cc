#include "tests/tolerance.hpp"

namespace gesturecl::testing {

namespace {

::testing::AssertionResult result(const std::string& what, const Comparison& c, Tolerance tol) {
  if (c.ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << c.describe(what, tol);
}

}  // namespace

::testing::AssertionResult all_close(const std::string& what, const std::vector<float>& got,
                                     const std::vector<double>& want, Tolerance tol) {
  return result(what, compare(got, want, tol), tol);
}

::testing::AssertionResult all_close(const std::string& what, const std::vector<double>& got,
                                     const std::vector<double>& want, Tolerance tol) {
  return result(what, compare(got, want, tol), tol);
}

}  // namespace gesturecl::testing
