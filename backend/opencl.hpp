// The one place that includes the Khronos C++ bindings, with the version pinned to OpenCL 1.2
// so that every driver we target (PoCL, rusticl, oclgrind, vendor drivers) accepts the calls.
// Exceptions of the bindings stay off: backend/error.hpp turns error codes into exceptions that
// name the call and the error.
#pragma once

#ifndef CL_HPP_TARGET_OPENCL_VERSION
#define CL_HPP_TARGET_OPENCL_VERSION 120
#endif
#ifndef CL_HPP_MINIMUM_OPENCL_VERSION
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#endif
#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif

#include <CL/opencl.hpp>
