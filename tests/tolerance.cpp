#include "tests/tolerance.hpp"

#include <cmath>
#include <sstream>

namespace gesturecl::testing {

namespace {

template <typename G>
::testing::AssertionResult compare(const std::string& what, const std::vector<G>& got,
                                   const std::vector<double>& want, Tolerance tol) {
  if (got.size() != want.size()) {
    return ::testing::AssertionFailure() << what << ": " << got.size() << " values, expected "
                                         << want.size();
  }
  std::ostringstream first;
  size_t bad = 0;
  double worst = 0.0;
  for (size_t i = 0; i < got.size(); ++i) {
    const double g = static_cast<double>(got[i]), w = want[i];
    const double err = std::fabs(g - w);
    const bool ok = std::isfinite(g) && err <= tol.abs + tol.rel * std::fabs(w);
    if (!ok) {
      if (bad < 8) first << "\n  [" << i << "] got " << g << ", expected " << w << " (error " << err << ")";
      ++bad;
    }
    if (std::isfinite(err) && err > worst) worst = err;
  }
  if (bad == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << ": " << bad << " of " << got.size()
                                       << " values outside |g-w| <= " << tol.abs << " + "
                                       << tol.rel << "|w| (largest error " << worst << ")"
                                       << first.str();
}

}  // namespace

::testing::AssertionResult all_close(const std::string& what, const std::vector<float>& got,
                                     const std::vector<double>& want, Tolerance tol) {
  return compare(what, got, want, tol);
}

::testing::AssertionResult all_close(const std::string& what, const std::vector<double>& got,
                                     const std::vector<double>& want, Tolerance tol) {
  return compare(what, got, want, tol);
}

}  // namespace gesturecl::testing
