// A kernel of a built program, with argument setting and a checked launch.
//
// The local size a caller passes to launch() is a preference, never an assumption: a kernel that
// uses local memory and barriers (the SIMT GEMM and steps) takes its tile from the local size
// fit_local() gives, and no other depends on its work-group's shape, so launch() fits the preference to the
// limits (fit_local: the kernel's CL_KERNEL_WORK_GROUP_SIZE, the device's
// CL_DEVICE_MAX_WORK_GROUP_SIZE and CL_DEVICE_MAX_WORK_ITEM_SIZES, and the optional cap
// $GESTURECL_MAX_WORK_GROUP_SIZE, which lets the ordinary suite run with a small limit such as
// llvmpipe's 32). It then rounds each global size up to a multiple of the local size (so kernels
// guard their index against the true size in every dimension) and returns the event, which
// carries profiling times because the queue has profiling on.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

#include "backend/buffer.hpp"
#include "backend/context.hpp"
#include "backend/error.hpp"

namespace gesturecl {

// llvmpipe (Mesa's rusticl on the CPU) ends a work-item's loops after this many iterations in
// all, without an error (tests/drivers/llvmpipe_loop_limit.c): every kernel keeps each
// work-item's loop count within it, at every size a config allows.
constexpr long kWorkItemLoopBudget = 65535;

// Up to three dimensions; unused dimensions are 1. Local {0,0,0} lets the driver choose.
struct Range {
  std::array<std::size_t, 3> size{1, 1, 1};
  std::size_t dims = 1;
  Range() = default;
  Range(std::size_t x) : size{x, 1, 1}, dims(1) {}  // NOLINT: implicit on purpose
  Range(std::size_t x, std::size_t y) : size{x, y, 1}, dims(2) {}
  Range(std::size_t x, std::size_t y, std::size_t z) : size{x, y, z}, dims(3) {}
  std::size_t total() const { return size[0] * size[1] * size[2]; }
};

class Kernel {
 public:
  Kernel() = default;
  // The kernel `name` of the program built from `files` with `extra_options` (cached by ctx).
  Kernel(Context& ctx, const std::vector<std::string>& files, const std::string& name,
         const std::string& extra_options = "");
  // The kernel `name` of an already built program (see Context::build_source).
  static Kernel from_program(Context& ctx, const cl::Program& program, const std::string& name);

  const std::string& name() const { return name_; }
  // The largest work-group this kernel is launched with: the least of CL_KERNEL_WORK_GROUP_SIZE,
  // CL_DEVICE_MAX_WORK_GROUP_SIZE and $GESTURECL_MAX_WORK_GROUP_SIZE when set.
  std::size_t max_work_group_size() const { return max_work_group_size_; }
  // The work-group launch() uses for a preferred one: while its total exceeds
  // max_work_group_size(), or a dimension exceeds CL_DEVICE_MAX_WORK_ITEM_SIZES, the largest
  // dimension is halved. A preference that fits is returned unchanged.
  Range fit_local(const Range& preferred) const;

  // The kernel's argument count, CL_KERNEL_NUM_ARGS, read when the kernel is created.
  cl_uint num_args() const { return num_args_; }
  // The arguments' names as the kernel source declares them (CL_KERNEL_ARG_NAME; programs are
  // built with -cl-kernel-arg-info), read when the kernel is created; empty where the driver
  // does not report them.
  const std::vector<std::string>& arg_names() const { return arg_names_; }
  // Checks that arguments first, first + 1, ... are named `names` in the kernel: a host whose
  // positional argument list fell out of step with a reordered or renamed kernel parameter
  // fails here, naming the position and both names, before any launch. Returns false (nothing
  // checked) where the driver reports no names; throws BackendError on a mismatch.
  bool expect_arg_names(cl_uint first, const std::vector<std::string>& names) const;

  // Sets every argument, 0, 1, ... in order: exactly num_args() values, or a BackendError that
  // names the kernel and both counts (a host call that fell out of step with its kernel fails
  // here, not as a wrong result). Buffers pass their cl_mem; other values by value.
  template <typename... Args>
  Kernel& args(const Args&... values) {
    check_count(0, sizeof...(values), true);
    cl_uint index = 0;
    (set_arg(index++, values), ...);
    return *this;
  }
  // Sets arguments first, first + 1, ... in order (a kernel whose arguments come in groups);
  // the group must lie inside num_args(). launch() refuses while any argument was never set.
  template <typename... Args>
  Kernel& args_from(cl_uint first, const Args&... values) {
    check_count(first, sizeof...(values), false);
    cl_uint index = first;
    (set_arg(index++, values), ...);
    return *this;
  }

  // Enqueues the kernel over `global` items in work-groups of fit_local(local) (global rounded
  // up, see above). A local of 0 in the first dimension lets the driver choose.
  cl::Event launch(const Range& global, const Range& local = Range(0));

 private:
  void check_count(cl_uint first, std::size_t count, bool all) const;
  // GESTURECL_FAULT=nan:...: every writable __global float argument := NaN (backend/fault.hpp).
  void poison_output();
  std::string describe_arg(cl_uint index) const;  // "5 (Wb1)", or "5" without names
  void mark_set(cl_uint index) {
    if (!set_[index]) {
      set_[index] = true;
      --unset_;
    }
  }
  template <typename T>
  void set_arg(cl_uint index, const Buffer<T>& buffer) {
    cl_check(kernel_.setArg(index, buffer.cl()), "clSetKernelArg",
             name_ + " argument " + std::to_string(index));
    mark_set(index);
    arg_mem_[index] = buffer.cl()();
  }
  // A null __global pointer (OpenCL 1.2 allows it); kernels test such pointers for 0.
  void set_arg(cl_uint index, std::nullptr_t) {
    cl_check(kernel_.setArg(index, sizeof(cl_mem), nullptr), "clSetKernelArg",
             name_ + " argument " + std::to_string(index) + " (null buffer)");
    mark_set(index);
    arg_mem_[index] = nullptr;
  }
  // A buffer that may be absent: null when the pointer is null.
  template <typename T>
  void set_arg(cl_uint index, const Buffer<T>* buffer) {
    if (buffer) set_arg(index, *buffer); else set_arg(index, nullptr);
  }
  template <typename T>
  void set_arg(cl_uint index, Buffer<T>* buffer) {
    set_arg(index, static_cast<const Buffer<T>*>(buffer));
  }
  template <typename T>
  void set_arg(cl_uint index, const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "kernel arguments are plain values");
    static_assert(!std::is_pointer_v<T>, "host pointers cannot be kernel arguments");
    cl_check(kernel_.setArg(index, sizeof(T), &value), "clSetKernelArg",
             name_ + " argument " + std::to_string(index));
    mark_set(index);
  }

  Context* ctx_ = nullptr;
  cl::Kernel kernel_;
  std::string name_;
  std::size_t max_work_group_size_ = 0;
  cl_uint num_args_ = 0;
  std::vector<std::string> arg_names_;
  std::vector<bool> set_;  // which arguments have been set since creation
  std::vector<cl_mem> arg_mem_;  // the buffer of each argument (null for the others)
  cl_uint unset_ = 0;      // how many have not
};

}  // namespace gesturecl
