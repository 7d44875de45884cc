// Device time of enqueued work, from OpenCL profiling events (the queue has profiling on), and
// a per-kernel breakdown of it (LaunchProfile).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "backend/error.hpp"
#include "backend/opencl.hpp"

namespace gesturecl {

class Context;

// Whether a driver's profiling timestamps can time anything: both commands of a probe (one
// enqueued after the other on an in-order queue) have non-zero times with end >= start, the
// second does not start before the first ends, and at least one took time. Mesa's rusticl 22.3
// answers 0 for every timestamp. Context::timestamps_usable() runs the probe.
bool timestamps_usable(cl_ulong first_start, cl_ulong first_end, cl_ulong second_start,
                       cl_ulong second_end);

// Seconds between CL_PROFILING_COMMAND_START of `first` and CL_PROFILING_COMMAND_END of `last`
// (pass the same event twice for one command). Waits for `last`. Meaningful only where
// Context::timestamps_usable(); see measure_seconds for a timer that falls back to wall time.
inline double event_seconds(const cl::Event& first, const cl::Event& last) {
  cl_check(last.wait(), "clWaitForEvents");
  cl_ulong start = 0, end = 0;
  cl_check(first.getProfilingInfo(CL_PROFILING_COMMAND_START, &start), "clGetEventProfilingInfo");
  cl_check(last.getProfilingInfo(CL_PROFILING_COMMAND_END, &end), "clGetEventProfilingInfo");
  return static_cast<double>(end - start) * 1e-9;
}

// Seconds that `work` (which enqueues commands on ctx's queue) takes: device time between two
// markers where the driver's timestamps are usable, else wall time from a finished queue to
// the finish after the work (which includes the cost of enqueueing).
double measure_seconds(Context& ctx, const std::function<void()>& work);

// Where the device time of some enqueued work goes, kernel by kernel. While a LaunchProfile
// records (between its constructor and summary()), every Kernel::launch on its context keeps
// the kernel's name and event. summary() waits for the queue and sums, per kernel name, the
// launches and their device time (CL_PROFILING_COMMAND_START to _END; the sum, and the median and
// the minimum of one launch); `span` is the first
// launch's start to the last one's end, and span - the sum of kernel times is the time the
// device sat between launches (the cost of launching, on an in-order queue). One recording at a
// time per context; it only reads events, so the work runs as it would otherwise.
class LaunchProfile {
 public:
  struct Kernel {
    std::string name;
    std::uint64_t launches = 0;
    double seconds = 0.0;
    double median_seconds = 0.0;  // of one launch: on a shared machine, steadier than the mean
    double min_seconds = 0.0;     // the fastest launch
  };
  struct Summary {
    std::vector<Kernel> kernels;  // by device time, largest first
    std::uint64_t launches = 0;
    double kernel_seconds = 0.0;  // sum over kernels
    double span_seconds = 0.0;    // first start to last end
    bool timed = true;  // false where the driver's timestamps are unusable: launch counts only
  };

  // by_range: kernels are told apart by their global range too ("gemm_nn 32x4x1"), which
  // separates the shapes of one kernel.
  explicit LaunchProfile(Context& ctx, bool by_range = false);
  ~LaunchProfile();
  LaunchProfile(const LaunchProfile&) = delete;
  LaunchProfile& operator=(const LaunchProfile&) = delete;

  // Called by Kernel::launch while recording.
  void record(const std::string& name, const std::array<std::size_t, 3>& global, const cl::Event& event);

  // Stops recording (if not stopped yet) and summarises what was recorded.
  Summary summary();

 private:
  Context& ctx_;
  bool by_range_;
  bool recording_ = true;
  std::vector<std::pair<std::string, cl::Event>> launches_;
};

// The summary as a plain table, one kernel a line (name, launches, ms, share of kernel time,
// µs per launch), then the totals and the time between launches.
std::string format_launch_profile(const LaunchProfile::Summary& summary, std::size_t max_rows = 25);

}  // namespace gesturecl
