// Device time of enqueued work, from OpenCL profiling events (the queue has profiling on).
#pragma once

#include "backend/error.hpp"
#include "backend/opencl.hpp"

namespace gesturecl {

// Seconds between CL_PROFILING_COMMAND_START of `first` and CL_PROFILING_COMMAND_END of `last`
// (pass the same event twice for one command). Waits for `last`.
inline double event_seconds(const cl::Event& first, const cl::Event& last) {
  cl_check(last.wait(), "clWaitForEvents");
  cl_ulong start = 0, end = 0;
  cl_check(first.getProfilingInfo(CL_PROFILING_COMMAND_START, &start), "clGetEventProfilingInfo");
  cl_check(last.getProfilingInfo(CL_PROFILING_COMMAND_END, &end), "clGetEventProfilingInfo");
  return static_cast<double>(end - start) * 1e-9;
}

}  // namespace gesturecl
