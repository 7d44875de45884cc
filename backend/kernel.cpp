#include "backend/kernel.hpp"

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <limits>

namespace gesturecl {

namespace {

// $GESTURECL_MAX_WORK_GROUP_SIZE: a cap on every kernel's work-group size (unset: none). Read
// when a kernel is made, so a test can set it for the kernels it makes.
std::size_t work_group_cap() {
  const char* v = std::getenv("GESTURECL_MAX_WORK_GROUP_SIZE");
  if (v == nullptr || *v == '\0') return 0;
  char* end = nullptr;
  const unsigned long long n = std::strtoull(v, &end, 10);
  if (*end != '\0' || v[0] == '-' || n == 0 || n > (1ull << 20)) {
    throw BackendError(std::string("GESTURECL_MAX_WORK_GROUP_SIZE='") + v +
                       "': expected a whole number of work-items from 1 to 1048576");
  }
  return static_cast<std::size_t>(n);
}

}  // namespace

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
  k.max_work_group_size_ = std::min(k.max_work_group_size_, ctx.device().max_work_group_size);
  if (const std::size_t cap = work_group_cap(); cap != 0) {
    k.max_work_group_size_ = std::min(k.max_work_group_size_, cap);
  }
  k.max_work_group_size_ = std::max<std::size_t>(k.max_work_group_size_, 1);
  cl_check(k.kernel_.getInfo(CL_KERNEL_NUM_ARGS, &k.num_args_), "clGetKernelInfo(CL_KERNEL_NUM_ARGS)", name);
  k.set_.assign(k.num_args_, false);
  k.arg_mem_.assign(k.num_args_, nullptr);
  k.unset_ = k.num_args_;
  for (cl_uint i = 0; i < k.num_args_; ++i) {
    std::string arg;
    if (k.kernel_.getArgInfo(i, CL_KERNEL_ARG_NAME, &arg) != CL_SUCCESS) {
      k.arg_names_.clear();  // CL_KERNEL_ARG_INFO_NOT_AVAILABLE: no names at all
      break;
    }
    while (!arg.empty() && arg.back() == '\0') arg.pop_back();
    k.arg_names_.push_back(arg);
  }
  return k;
}

bool Kernel::expect_arg_names(cl_uint first, const std::vector<std::string>& names) const {
  check_count(first, names.size(), false);
  if (arg_names_.empty()) return false;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& have = arg_names_[first + i];
    if (have != names[i]) {
      throw BackendError("kernel " + name_ + ": argument " + std::to_string(first + i) + " is '" + have +
                         "' in the kernel source, the host binds '" + names[i] + "' there");
    }
  }
  return true;
}

std::string Kernel::describe_arg(cl_uint index) const {
  std::string s = std::to_string(index);
  if (index < arg_names_.size()) s += " (" + arg_names_[index] + ")";
  return s;
}

void Kernel::check_count(cl_uint first, std::size_t count, bool all) const {
  if (ctx_ == nullptr) throw BackendError("arguments for an empty Kernel object");
  if (all && count != num_args_) {
    throw BackendError("kernel " + name_ + " takes " + std::to_string(num_args_) + " arguments (CL_KERNEL_NUM_ARGS), " +
                       "the host gives " + std::to_string(count));
  }
  if (first + count > num_args_) {
    throw BackendError("kernel " + name_ + " takes " + std::to_string(num_args_) + " arguments (CL_KERNEL_NUM_ARGS), " +
                       "the host sets " + std::to_string(first) + " .. " + std::to_string(first + count - 1));
  }
}

Range Kernel::fit_local(const Range& preferred) const {
  if (ctx_ == nullptr) throw BackendError("fit_local of an empty Kernel object");
  const std::vector<std::size_t>& item_limits = ctx_->device().max_work_item_sizes;
  Range local = preferred;
  for (std::size_t d = 0; d < local.dims; ++d) {
    local.size[d] = std::max<std::size_t>(local.size[d], 1);
    if (d < item_limits.size() && item_limits[d] > 0) {
      while (local.size[d] > item_limits[d]) local.size[d] /= 2;
    }
  }
  while (local.total() > max_work_group_size_) {
    std::size_t largest = 0;
    for (std::size_t d = 1; d < local.dims; ++d) {
      if (local.size[d] > local.size[largest]) largest = d;
    }
    local.size[largest] /= 2;
  }
  return local;
}

cl::Event Kernel::launch(const Range& global, const Range& local) {
  if (ctx_ == nullptr) throw BackendError("launch of an empty Kernel object");
  if (unset_ != 0) {
    cl_uint first = 0;
    while (first < num_args_ && set_[first]) ++first;
    throw BackendError("kernel " + name_ + ": argument " + describe_arg(first) + " of " + std::to_string(num_args_) +
                       " was never set (" + std::to_string(unset_) + " unset)");
  }
  const bool driver_chooses = local.size[0] == 0;
  const std::size_t dims = std::max(global.dims, driver_chooses ? std::size_t{1} : local.dims);

  cl::NDRange cl_global, cl_local = cl::NullRange;
  std::array<std::size_t, 3> rounded = global.size;
  Range fitted = local;
  if (!driver_chooses) {
    fitted = fit_local(local);
    for (std::size_t d = 0; d < dims; ++d) {
      rounded[d] = (global.size[d] + fitted.size[d] - 1) / fitted.size[d] * fitted.size[d];
    }
  }
  if (dims == 1) {
    cl_global = cl::NDRange(rounded[0]);
    if (!driver_chooses) cl_local = cl::NDRange(fitted.size[0]);
  } else if (dims == 2) {
    cl_global = cl::NDRange(rounded[0], rounded[1]);
    if (!driver_chooses) cl_local = cl::NDRange(fitted.size[0], fitted.size[1]);
  } else {
    cl_global = cl::NDRange(rounded[0], rounded[1], rounded[2]);
    if (!driver_chooses) cl_local = cl::NDRange(fitted.size[0], fitted.size[1], fitted.size[2]);
  }
  if (global.total() == 0) throw BackendError("kernel " + name_ + ": empty global range");

  cl::Event event;
  cl_check(ctx_->queue().enqueueNDRangeKernel(kernel_, cl::NullRange, cl_global, cl_local,
                                              nullptr, &event),
           "clEnqueueNDRangeKernel", name_);
  ctx_->count_launch();
  if (fault::g_armed && fault::nan_due(name_)) poison_output();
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

void Kernel::poison_output() {
  cl_check(ctx_->queue().finish(), "clFinish", name_);
  std::string spoiled;
  for (cl_uint i = 0; i < num_args_; ++i) {
    cl_kernel_arg_address_qualifier address = 0;
    cl_kernel_arg_type_qualifier type = 0;
    std::string type_name;
    if (arg_mem_[i] == nullptr || kernel_.getArgInfo(i, CL_KERNEL_ARG_ADDRESS_QUALIFIER, &address) != CL_SUCCESS ||
        kernel_.getArgInfo(i, CL_KERNEL_ARG_TYPE_QUALIFIER, &type) != CL_SUCCESS ||
        kernel_.getArgInfo(i, CL_KERNEL_ARG_TYPE_NAME, &type_name) != CL_SUCCESS) {
      continue;
    }
    if (address != CL_KERNEL_ARG_ADDRESS_GLOBAL || (type & CL_KERNEL_ARG_TYPE_CONST) != 0 ||
        type_name.rfind("float*", 0) != 0) {
      continue;
    }
    std::size_t bytes = 0;
    cl_check(clGetMemObjectInfo(arg_mem_[i], CL_MEM_SIZE, sizeof(bytes), &bytes, nullptr), "clGetMemObjectInfo");
    const std::vector<float> nan(bytes / sizeof(float), std::numeric_limits<float>::quiet_NaN());
    cl_check(clEnqueueWriteBuffer(ctx_->queue()(), arg_mem_[i], CL_TRUE, 0, nan.size() * sizeof(float), nan.data(), 0,
                                  nullptr, nullptr),
             "clEnqueueWriteBuffer", name_ + " (GESTURECL_FAULT's NaN)");
    spoiled += (spoiled.empty() ? "" : ", ") + describe_arg(i);
  }
  std::cerr << "[gesturecl] GESTURECL_FAULT: kernel " << name_ << " "
            << (spoiled.empty() ? "has no writable float buffer; no NaN written" : "wrote NaN into its arguments " + spoiled)
            << std::endl;
}

}  // namespace gesturecl
