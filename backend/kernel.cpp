#include "backend/kernel.hpp"

#include <algorithm>
#include <cstdlib>
#include <iostream>

namespace gesturecl {

Kernel::Kernel(Context& ctx, const std::vector<std::string>& files, const std::string& name,
               const std::string& extra_options)
    : Kernel(from_program(ctx, ctx.program(files, extra_options), name)) {}

Kernel Kernel::from_program(Context& ctx, const cl::Program& program, const std::string& name) {
  Kernel k;
  k.ctx_ = &ctx;
  k.name_ = name;
  cl_int err = CL_SUCCESS;
  k.kernel_ = cl::Kernel(program, name.c_str(), &err);
  cl_check(err, "clCreateKernel", name);
  err = k.kernel_.getWorkGroupInfo(ctx.device().device, CL_KERNEL_WORK_GROUP_SIZE,
                                   &k.max_work_group_size_);
  cl_check(err, "clGetKernelWorkGroupInfo", name);
  return k;
}

cl::Event Kernel::launch(const Range& global, const Range& local) {
  if (ctx_ == nullptr) throw BackendError("launch of an empty Kernel object");
  const DeviceInfo& dev = ctx_->device();
  const bool driver_chooses = local.size[0] == 0;
  const std::size_t dims = std::max(global.dims, driver_chooses ? std::size_t{1} : local.dims);

  cl::NDRange cl_global, cl_local = cl::NullRange;
  std::array<std::size_t, 3> rounded = global.size;
  if (!driver_chooses) {
    const std::size_t limit = std::min(max_work_group_size_, dev.max_work_group_size);
    if (local.total() > limit) {
      throw BackendError("kernel " + name_ + ": local size " + std::to_string(local.total()) +
                         " exceeds the limit " + std::to_string(limit) +
                         " (CL_KERNEL_WORK_GROUP_SIZE " + std::to_string(max_work_group_size_) +
                         ", CL_DEVICE_MAX_WORK_GROUP_SIZE " +
                         std::to_string(dev.max_work_group_size) + ") on " + dev.device_name);
    }
    for (std::size_t d = 0; d < dims; ++d) {
      if (d < dev.max_work_item_sizes.size() && local.size[d] > dev.max_work_item_sizes[d]) {
        throw BackendError("kernel " + name_ + ": local size " + std::to_string(local.size[d]) +
                           " in dimension " + std::to_string(d) +
                           " exceeds CL_DEVICE_MAX_WORK_ITEM_SIZES " +
                           std::to_string(dev.max_work_item_sizes[d]));
      }
      rounded[d] = (global.size[d] + local.size[d] - 1) / local.size[d] * local.size[d];
    }
  }
  if (dims == 1) {
    cl_global = cl::NDRange(rounded[0]);
    if (!driver_chooses) cl_local = cl::NDRange(local.size[0]);
  } else if (dims == 2) {
    cl_global = cl::NDRange(rounded[0], rounded[1]);
    if (!driver_chooses) cl_local = cl::NDRange(local.size[0], local.size[1]);
  } else {
    cl_global = cl::NDRange(rounded[0], rounded[1], rounded[2]);
    if (!driver_chooses) cl_local = cl::NDRange(local.size[0], local.size[1], local.size[2]);
  }
  if (global.total() == 0) throw BackendError("kernel " + name_ + ": empty global range");

  cl::Event event;
  cl_check(ctx_->queue().enqueueNDRangeKernel(kernel_, cl::NullRange, cl_global, cl_local,
                                              nullptr, &event),
           "clEnqueueNDRangeKernel", name_);
  ctx_->count_launch();
  if (LaunchProfile* profile = ctx_->launch_profile()) profile->record(name_, rounded, event);
  // GESTURECL_TRACE_LAUNCHES=1: name every launch and wait for it, so that a driver crash or
  // hang points at its kernel.
  static const bool trace = [] {
    const char* v = std::getenv("GESTURECL_TRACE_LAUNCHES");
    return v != nullptr && *v != '\0' && *v != '0';
  }();
  if (trace) {
    std::cerr << "[gesturecl] launch " << name_ << " global " << rounded[0] << "x" << rounded[1]
              << "x" << rounded[2] << std::endl;
    cl_check(ctx_->queue().finish(), "clFinish", name_);
  }
  return event;
}

}  // namespace gesturecl
