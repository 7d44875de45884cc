// `gesturecl conformance`: every kernel family, forward and backward, on one device against the
// double-precision host references of conformance/reference/ (the ones the test suites use),
// at odd shapes (1, 3, 7, 33, 93, 257: tails of every tile) and at the paper's sizes.
//
// A family passes when every tensor of every shape is within its tolerance
// (conformance/compare.hpp). Per family the report gives the checks made, the largest error
// relative to what its tolerance allows (<= 1 passes), the first mismatch (shape, tensor,
// element, got, expected), and the device time of the family's work, beside the same work on a
// peer device (the first PoCL device) when one is given; each family runs twice on each device,
// the first run checked, the second timed (the first pays for program builds). No kernel needs
// fp64: the references run on the host.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "backend/context.hpp"

namespace gesturecl::conformance {

struct FamilyResult {
  std::string family;
  bool pass = true;
  int checks = 0;             // tensors compared
  int failed = 0;             // of those, outside their tolerance
  double worst_ratio = 0.0;   // largest error / allowed error over all checks
  std::string worst_at;       // "gemm_nt M7_N93_K257 C" where that was
  std::string first_failure;  // "M7_N93_K257 C[94]: got -0.66, expected 3.77 (...)", or the exception
  double seconds = 0.0;       // the family's device work on the device under test
  double peer_seconds = -1.0; // the same work on the peer device; < 0 when there is none
};

struct Report {
  std::string device, peer_device;  // labels; peer_device empty when there is none
  bool timed = true;                // false: the device's timestamps are unusable, times are wall
  bool quick = false;
  std::vector<FamilyResult> families;
  bool pass() const;
};

// The families, in the order they run: gemm, lstm, bilstm, gru, minibatch, dense, batchnorm,
// softmax, losses, sequence, optimizers, reductions.
std::vector<std::string> family_names();

// Runs the families on ctx (only those named in `only`, when it is not empty). quick: the odd
// shapes only (seconds on PoCL); otherwise the paper's sizes too. peer: a second context whose
// device runs the same work for the time comparison, or null. progress: a line per family.
Report run(Context& ctx, bool quick, Context* peer = nullptr, std::ostream* progress = nullptr,
           const std::vector<std::string>& only = {});

// The report as a table a person reads, and as JSON.
std::string format_report(const Report& report);
std::string report_json(const Report& report);

}  // namespace gesturecl::conformance
