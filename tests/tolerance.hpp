// The one tolerance helper of the test suites: gtest assertions over the comparison rule of
// conformance/compare.hpp (which `gesturecl conformance` uses too). On failure the message
// names the tensor, counts the mismatches and prints the first ones with their index.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "conformance/compare.hpp"

namespace gesturecl::testing {

using gesturecl::kFloatTolerance;
using gesturecl::Tolerance;

::testing::AssertionResult all_close(const std::string& what, const std::vector<float>& got,
                                     const std::vector<double>& want, Tolerance tol);

// The same for two double vectors (reference backward against finite differences).
::testing::AssertionResult all_close(const std::string& what, const std::vector<double>& got,
                                     const std::vector<double>& want, Tolerance tol);

}  // namespace gesturecl::testing
