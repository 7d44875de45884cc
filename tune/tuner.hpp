// `gesturecl tune`: for each group of tunable kernels (gemm, lstm, gru, batchnorm;
// backend/tuning.hpp), every candidate set of its parameters is built in a fresh Context on the device, run once on the
// group's cases at the paper's shapes and checked against the double-precision host references
// of conformance/reference/ (the tolerances `gesturecl conformance` uses), then, if it passed,
// timed: the median of 5 runs per case (--quick: 3), or of as many as fit 3 s (--quick: 1 s),
// at least one (device time where the driver's timestamps are usable, else wall time). The
// candidate with the least total time wins its group if, timed again in turn with the defaults
// (a confirmation round), it is at least 3 % faster than they are (closer is the noise of a
// shared machine, and the defaults stay). The groups run in
// order, each later group measured with the earlier groups' winners in place (the LSTM's input
// projection is a GEMM). The device's own defaults are always among the candidates, so a tuned
// file is never slower than the defaults on the cases measured, within the timing's noise.
//
// The cases (paper sizes: T = 100, B = 32, I = H = 256; the GEMMs of its layers):
//   gemm  NN, TN and NT products at 64x1024x256, 6400x63x256 and 256x1024x512 (M x N x K), and
//         the input projection 6400x1024x256 (NN)
//   lstm  forward + backward, T 100, B 32, I = H = 256
//   gru   forward + backward at the same shape, and forward alone at B = 1 over 400 steps (the
//         generator's path)
//   batchnorm  training forward + backward over 6400 rows x 256 features
// The candidates:
//   gemm  the CPU shape with either register tile; the SIMT shape at every work-group side,
//         outputs per work-item, and staging (direct, or local memory at each slice depth).
//         --quick: the CPU shape's two tiles and the SIMT shape at side 16 with 2 or 4 outputs
//         and the device's default staging.
//   lstm, gru  fused steps with either register tile, or each step as a GEMM and a pointwise
//         kernel.
//   batchnorm  16 features per work-item (one float16) or 1.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "backend/device.hpp"
#include "backend/tuning.hpp"

namespace gesturecl::tune {

struct TuneOptions {
  bool quick = false;               // fewer candidates and runs (about a minute on PoCL, 2 cores)
  std::vector<std::string> groups;  // only these of tuning_groups() (empty: all)
  std::ostream* progress = nullptr; // a line per candidate
};

struct Candidate {
  Tuning values;                // the group's parameters (and the earlier groups' winners)
  std::string label;            // "simt 16x16 wpt 4 direct"
  bool is_default = false;      // the device's defaults for this group
  bool pass = false;            // every case within its tolerance
  std::string failure;          // the first mismatch or exception, when it did not pass
  std::vector<double> seconds;  // per case, the median of the timed runs (empty unless pass)
  double total() const;
};

struct GroupResult {
  std::string group;
  std::vector<std::string> cases;
  std::vector<Candidate> candidates;
  int best = -1;           // index of the chosen candidate (-1: none passed)
  // The confirmation round (the fastest and the defaults timed again in turn), when the fastest
  // was not the defaults: their totals, and whether the defaults stayed (not 3 % slower).
  double confirm_best_seconds = 0.0, confirm_default_seconds = 0.0;
  bool within_margin = false;
  int default_index = -1;  // index of the defaults' candidate
};

struct TuneReport {
  std::string device;  // the device's label
  bool quick = false;
  bool timed = true;   // false: wall times (the driver's timestamps are unusable)
  int runs = 0;        // timed runs per case, at most
  std::string date;    // when it ran, UTC (2026-12-25T02:00:00Z)
  std::vector<GroupResult> groups;
  // The winners' parameters of every group that had a passing candidate.
  Tuning best() const;
};

// Throws std::invalid_argument for a group that is not one of tuning_groups(), and
// std::runtime_error when $GESTURECL_KERNEL_FAMILY or $GESTURECL_REGISTER_TILE is set (they
// override every candidate, so nothing could be measured).
TuneReport run_tuner(const DeviceInfo& device, const TuneOptions& options);

// The report as tables a person reads (per group: each candidate's time per case, the winner,
// and the winner against the defaults case by case), and as JSON (the tuning file's "tuned"),
// keeping from `previous` (an earlier "tuned") the groups not measured this time.
std::string format_report(const TuneReport& report);
std::string report_json(const TuneReport& report, const std::string& previous = "{}");

}  // namespace gesturecl::tune
