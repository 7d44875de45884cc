// Errors of the OpenCL host layer. Every failing OpenCL call becomes a ClError whose message names
// the call and the error by name ("clEnqueueNDRangeKernel: CL_INVALID_WORK_GROUP_SIZE (-54)").
// Device selection and program builds have their own exception types so callers and tests can
// tell them apart; all derive from BackendError.
#pragma once

#include <stdexcept>
#include <string>

#include "backend/fault.hpp"

namespace gesturecl {

class BackendError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An OpenCL call returned an error code.
class ClError : public BackendError {
 public:
  ClError(int code, const std::string& call, const std::string& detail = "");
  int code() const { return code_; }

 private:
  int code_;
};

// No device matches a selection, or no OpenCL platform is installed. The message lists what exists.
class DeviceSelectionError : public BackendError {
 public:
  using BackendError::BackendError;
};

// clBuildProgram failed. The message holds the kernel file, the options and the full build log.
class BuildError : public BackendError {
 public:
  BuildError(const std::string& file, const std::string& options, const std::string& log);
  const std::string& log() const { return log_; }

 private:
  std::string log_;
};

// "CL_INVALID_WORK_GROUP_SIZE" for -54; "CL_UNKNOWN_ERROR" for codes OpenCL 1.2 does not define.
const char* cl_error_name(int code);

// Throws ClError when code is not CL_SUCCESS. detail is appended to the message (a kernel name,
// a buffer size) when it helps the reader find the failing place. Under GESTURECL_FAULT
// (backend/fault.hpp) a call that succeeded may be made to fail here.
inline void cl_check(int code, const char* call, const std::string& detail = "") {
  if (code != 0) throw ClError(code, call, detail);
  if (fault::g_armed) fault::on_call(call, detail);
}

}  // namespace gesturecl
