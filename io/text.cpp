#include "io/text.hpp"

#include <cmath>
#include <cstdio>

namespace gesturecl::io {

std::string number(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "NaN" : (v > 0 ? "inf" : "-inf");
  char text[64];
  if (std::fabs(v) >= 1e6) {
    std::snprintf(text, sizeof text, "%.4g", v);
  } else if (std::fabs(v) >= 1000) {
    std::snprintf(text, sizeof text, "%.0f", v);
  } else {
    std::snprintf(text, sizeof text, "%.4g", v);
  }
  std::string s = text;
  if (s == "-0") s = "0";
  return s;
}

std::string count(long long n, const std::string& singular, const std::string& plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural.empty() ? singular + "s" : plural);
}

std::string untagged(const std::string& what) {
  if (!what.empty() && what[0] == '[') {
    const std::size_t end = what.find("] ");
    if (end != std::string::npos) return what.substr(end + 2);
  }
  return what;
}

std::string shortened(const std::string& text, std::size_t max) {
  if (text.size() <= max) return text;
  return text.substr(0, 40) + "... (" + std::to_string(text.size()) + " characters)";
}

}  // namespace gesturecl::io
