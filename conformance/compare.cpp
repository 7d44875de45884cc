#include "conformance/compare.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace gesturecl {

namespace {

template <typename G>
Comparison compare_values(const std::vector<G>& got, const std::vector<double>& want, Tolerance tol) {
  Comparison c;
  c.got_size = got.size();
  c.want_size = want.size();
  if (got.size() != want.size()) {
    c.size_mismatch = true;
    return c;
  }
  c.count = got.size();
  std::ostringstream lines;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double g = static_cast<double>(got[i]), w = want[i];
    const double err = std::fabs(g - w);
    const double allowed = tol.abs + tol.rel * std::fabs(w);
    const bool ok = std::isfinite(g) && err <= allowed;
    if (!ok) {
      if (c.bad == 0) {
        c.first_bad = i;
        c.first_got = g;
        c.first_want = w;
      }
      if (c.bad < 8) lines << "\n  [" << i << "] got " << g << ", expected " << w << " (error " << err << ")";
      ++c.bad;
    }
    if (std::isfinite(err)) {
      if (err > c.worst_error) c.worst_error = err;
      if (allowed > 0 && err / allowed > c.worst_ratio) c.worst_ratio = err / allowed;
    } else {
      c.worst_ratio = std::numeric_limits<double>::infinity();
    }
  }
  c.first_lines = lines.str();
  return c;
}

}  // namespace

std::string Comparison::describe(const std::string& what, Tolerance tol) const {
  std::ostringstream out;
  if (size_mismatch) {
    out << what << ": " << got_size << " values, expected " << want_size;
    return out.str();
  }
  out << what << ": " << bad << " of " << count << " values outside |g-w| <= " << tol.abs << " + "
      << tol.rel << "|w| (largest error " << worst_error << ")" << first_lines;
  return out.str();
}

Comparison compare(const std::vector<float>& got, const std::vector<double>& want, Tolerance tol) {
  return compare_values(got, want, tol);
}

Comparison compare(const std::vector<double>& got, const std::vector<double>& want, Tolerance tol) {
  return compare_values(got, want, tol);
}

}  // namespace gesturecl
