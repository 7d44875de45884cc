// Fault injection: GESTURECL_FAULT makes the backend fail on purpose, so that the tests can prove
// what a user sees when a driver fails in the middle of a run (tests/faults/fault_test.sh):
//
//   GESTURECL_FAULT=CALL:N:ERROR    the N-th OpenCL call named CALL (counted from 1 over the
//                                   process) fails with ERROR: CALL is a name cl_check is given
//                                   (clEnqueueNDRangeKernel, clCreateBuffer, clEnqueueReadBuffer,
//                                   clEnqueueWriteBuffer, clBuildProgram, ...) or `any`; ERROR
//                                   a CL_ name (CL_OUT_OF_RESOURCES, CL_OUT_OF_HOST_MEMORY,
//                                   CL_MEM_OBJECT_ALLOCATION_FAILURE, ...) or its number
//   GESTURECL_FAULT=nan:N[:KERNEL]  when the N-th launch (of the kernel KERNEL, or of any) has
//                                   run, every element of each of its writable (not const)
//                                   __global float arguments becomes NaN: a kernel whose
//                                   output a fault spoiled
//   GESTURECL_FAULT=kill:N:before   the process dies of SIGKILL at the N-th commit of a file
//   GESTURECL_FAULT=kill:N:after    written atomically (io/atomic_file.hpp), its bytes complete
//                                   and not yet renamed over the target, or just after the rename
//                                   (a checkpoint, a history snapshot, a stage result, the model)
//   GESTURECL_FAULT=count           nothing fails; at exit, standard error has one line of how
//                                   many calls of each name and launches of each kernel ran, and
//                                   one of how many commits (a sweep chooses its N from them)
//
// Several specs may be given, comma-separated. The call still runs; the error replaces its
// success (the caller cannot tell), and the ClError's message says it was injected. Without
// the variable the only cost is one test of a bool in cl_check.
#pragma once

#include <string>

namespace gesturecl::fault {

// Whether GESTURECL_FAULT (or arm()) set anything; read from the environment at start-up.
extern bool g_armed;

// cl_check of a call that succeeded, while armed: throws the injected ClError when this call
// is the one chosen, and counts it.
void on_call(const char* call, const std::string& detail);
// After a launch of `kernel`, while armed: whether a NaN is to be written into its output now.
bool nan_due(const std::string& kernel);

// Replaces the specs (the tests' way in; GESTURECL_FAULT's at start-up). Throws BackendError
// naming the spec and what is wrong with it. An empty text disarms.
void arm(const std::string& specs);
void disarm();

}  // namespace gesturecl::fault
