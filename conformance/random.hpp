// Deterministic inputs for device-vs-reference checks (the test suites and the conformance
// command draw the same numbers), and float/double conversion.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace gesturecl {

// Uniform values in [lo, hi), rounded to float so that device and reference see the same numbers.
inline std::vector<double> random_values(std::size_t n, std::uint32_t seed, double lo = -1.0,
                                         double hi = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dist(lo, hi);
  std::vector<double> v(n);
  for (double& x : v) x = static_cast<float>(dist(rng));
  return v;
}

inline std::vector<float> to_float(const std::vector<double>& v) {
  return std::vector<float>(v.begin(), v.end());
}
inline std::vector<double> to_double(const std::vector<float>& v) {
  return std::vector<double>(v.begin(), v.end());
}

}  // namespace gesturecl
