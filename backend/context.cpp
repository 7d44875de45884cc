#include "backend/context.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "backend/error.hpp"
#include "backend/kernel_source.hpp"
#include "backend/profiling.hpp"
#include "backend/verbosity.hpp"

namespace gesturecl {

namespace {

std::string join(const std::vector<std::string>& parts, const char* sep) {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? sep : "") + parts[i];
  return out;
}

}  // namespace

Context::Context(DeviceInfo device, Tuning tuning) : device_(std::move(device)), tuning_(std::move(tuning)) {
  cl_int err = CL_SUCCESS;
  context_ = cl::Context(device_.device, nullptr, nullptr, nullptr, &err);
  cl_check(err, "clCreateContext", device_.device_name);
  queue_ = cl::CommandQueue(context_, device_.device, CL_QUEUE_PROFILING_ENABLE, &err);
  cl_check(err, "clCreateCommandQueue", device_.device_name);

  // -cl-kernel-arg-info: the kernels' argument names, which the layers check their positional
  // argument lists against (Kernel::expect_arg_names).
  base_options_ = "-cl-std=CL1.2 -cl-kernel-arg-info";
  base_options_ += device_.fp64 ? " -DGESTURECL_HAS_FP64=1" : " -DGESTURECL_HAS_FP64=0";
  if (device_.type == "CPU") base_options_ += " -DGESTURECL_DEVICE_CPU=1";
  if (device_.type == "GPU") base_options_ += " -DGESTURECL_DEVICE_GPU=1";
  wide_vectors_ = device_.native_float_width >= 16;
  const char* tile = std::getenv("GESTURECL_REGISTER_TILE");
  const bool tile_forced = tile != nullptr && *tile != '\0';
  if (tile_forced) {
    const std::string t = tile;
    if (t != "wide" && t != "passes") {
      throw BackendError("GESTURECL_REGISTER_TILE='" + t + "': expected 'wide' or 'passes'");
    }
    wide_vectors_ = t == "wide";
  }
  // Each kernel's register tile (a program's -DGESTURECL_WIDE_VECTORS, tile_option()).
  const char* tile_parameters[3] = {"gemm.register_tile", "lstm.register_tile", "gru.register_tile"};
  for (int user = 0; user < 3; ++user) {
    const auto tuned = tuning_.get(tile_parameters[user]);
    wide_tiles_[user] = tile_forced || !tuned ? wide_vectors_ : *tuned == "wide";
  }
  gemm_simt_.local = device_.local_mem_dedicated;
  if (const auto v = tuning_.get("gemm.simt_group")) gemm_simt_.group = std::stoi(*v);
  if (const auto v = tuning_.get("gemm.simt_outputs")) gemm_simt_.outputs = std::stoi(*v);
  if (const auto v = tuning_.get("gemm.simt_depth")) gemm_simt_.depth = std::stoi(*v);
  if (const auto v = tuning_.get("gemm.simt_local")) gemm_simt_.local = *v == "1";
  // The kernels' multiply-adds (GESTURECL_FMA(a, b, c) = a * b + c): fma() where the device
  // fuses in hardware (CL_FP_FMA), mad() where it does not. There fma() must give the correctly
  // rounded result and is emulated lane by lane: on Mesa's llvmpipe, creating the GRU's fused
  // forward step took 211 s with fma() and 0.1 s with mad(), which lets the driver multiply and
  // add. PoCL's mad() does not fuse: on the AVX2 CPU it made the LSTM's forward 21 % slower.
  base_options_ += device_.fp32_fma ? " -DGESTURECL_FMA=fma" : " -DGESTURECL_FMA=mad";
  // __builtin_prefetch in the LSTM's fused steps (rnn.cl, RNN_PREFETCH) on PoCL's CPU
  // device only (DeviceInfo::native_prefetch).
  base_options_ += device_.native_prefetch ? " -DGESTURECL_NATIVE_PREFETCH=1"
                                           : " -DGESTURECL_NATIVE_PREFETCH=0";
}

cl::Program Context::build_source(const std::string& label, const std::string& source,
                                  const std::string& extra_options) {
  cl_int err = CL_SUCCESS;
  cl::Program program(context_, source, false, &err);
  cl_check(err, "clCreateProgramWithSource", label);
  const std::string options = base_options_ + (extra_options.empty() ? "" : " " + extra_options);
  const std::vector<cl::Device> devices{device_.device};
  const auto t0 = std::chrono::steady_clock::now();
  err = program.build(devices, options.c_str());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (err == CL_BUILD_PROGRAM_FAILURE || err == CL_INVALID_BUILD_OPTIONS ||
      err == CL_COMPILER_NOT_AVAILABLE) {
    std::string log;
    program.getBuildInfo(device_.device, CL_PROGRAM_BUILD_LOG, &log);
    if (log.empty()) log = std::string("(the driver gave no log; clBuildProgram returned ") +
                           cl_error_name(err) + ")";
    throw BuildError(label, options, log);
  }
  cl_check(err, "clBuildProgram", label);
  // A successful build's log (the compiler's warnings and remarks) only with --verbose: the
  // kernels are meant to compile without warnings, and a driver's chatter is not a result.
  if (verbosity() == Verbosity::Verbose) {
    std::string log;
    program.getBuildInfo(device_.device, CL_PROGRAM_BUILD_LOG, &log);
    while (!log.empty() && (log.back() == '\n' || log.back() == ' ' || log.back() == '\0')) log.pop_back();
    std::cerr << "[gesturecl] built " << label << " in " << static_cast<long>(seconds * 1000 + 0.5) << " ms ("
              << options << ")" << (log.empty() ? "" : "; build log:\n" + log) << "\n";
  }
  return program;
}

const cl::Program& Context::program(const std::vector<std::string>& files,
                                    const std::string& extra_options) {
  const std::string label = join(files, "+");
  std::lock_guard<std::mutex> lock(mutex_);
  auto key = std::make_pair(label, extra_options);
  auto it = programs_.find(key);
  if (it != programs_.end()) return *it->second;
  auto program = std::make_unique<cl::Program>(build_cached(label, program_source(files), extra_options));
  return *programs_.emplace(std::move(key), std::move(program)).first->second;
}

std::string Context::program_source(const std::vector<std::string>& files) {
  std::string source;
  for (const std::string& file : files) source += "// ---- " + file + "\n" + kernel_source(file) + "\n";
  return source;
}

std::string Context::program_key(const std::vector<std::string>& files, const std::string& extra_options) const {
  return source_key(program_source(files), extra_options);
}

std::string Context::source_key(const std::string& source, const std::string& extra_options) const {
  const std::string options = base_options_ + (extra_options.empty() ? "" : " " + extra_options);
  return ProgramCache::key(device_.platform_name, device_.platform_version, device_.device_name,
                           device_.driver_version, options, source);
}

cl::Program Context::build_cached(const std::string& label, const std::string& source,
                                  const std::string& extra_options) {
  if (program_cache_.empty()) {
    ++programs_built_;
    return build_source(label, source, extra_options);
  }
  const std::string options = base_options_ + (extra_options.empty() ? "" : " " + extra_options);
  const std::string key = source_key(source, extra_options);
  const bool verbose = verbosity() == Verbosity::Verbose;
  if (auto binary = program_cache_.load(key)) {
    const auto t0 = std::chrono::steady_clock::now();
    cl_int err = CL_SUCCESS;
    std::vector<cl_int> status;
    cl::Program program(context_, std::vector<cl::Device>{device_.device}, cl::Program::Binaries{*binary}, &status,
                        &err);
    if (err == CL_SUCCESS && !status.empty() && status[0] == CL_SUCCESS) {
      err = program.build(std::vector<cl::Device>{device_.device}, options.c_str());
    }
    if (err == CL_SUCCESS) {
      ++programs_loaded_;
      if (verbose) {
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cerr << "[gesturecl] loaded " << label << " from " << program_cache_.path_of(key).string() << " in "
                  << static_cast<long>(seconds * 1000 + 0.5) << " ms\n";
      }
      return program;
    }
    if (verbose) {
      std::cerr << "[gesturecl] " << program_cache_.path_of(key).string() << " did not load (" << cl_error_name(err)
                << "): building " << label << " from source\n";
    }
  }
  const auto t_build = std::chrono::steady_clock::now();
  cl::Program program = build_source(label, source, extra_options);
  ++programs_built_;
  const std::string device_key = ProgramCache::device_key(device_.platform_name, device_.platform_version,
                                                          device_.device_name, device_.driver_version);
  if (stores_refused_ < 0) stores_refused_ = program_cache_.stores_refused(device_key) ? 1 : 0;
  if (stores_refused_ == 1) return program;
  const auto t_store = std::chrono::steady_clock::now();
  std::vector<std::vector<unsigned char>> binaries;
  if (program.getInfo(CL_PROGRAM_BINARIES, &binaries) == CL_SUCCESS && binaries.size() == 1) {
    const bool stored = program_cache_.store(key, binaries[0]);
    const auto t_end = std::chrono::steady_clock::now();
    const long build_ms = static_cast<long>(std::chrono::duration<double>(t_store - t_build).count() * 1000 + 0.5);
    const long store_ms = static_cast<long>(std::chrono::duration<double>(t_end - t_store).count() * 1000 + 0.5);
    if (verbose) {
      std::cerr << "[gesturecl] " << (stored ? "stored " : "could not store ") << label << " ("
                << binaries[0].size() << " bytes, " << store_ms << " ms) " << (stored ? "in " : "to ")
                << program_cache_.path_of(key).string() << "\n";
    }
    // The binary cost more than the build it saves (a driver that compiles every kernel to give
    // it): no more stores for this device, in this process or any later one.
    if (store_ms > build_ms) {
      stores_refused_ = 1;
      program_cache_.refuse_stores(device_key, "giving and writing the binary of " + label + " took " +
                                                   std::to_string(store_ms) + " ms, building it from source " +
                                                   std::to_string(build_ms) + " ms");
      if (verbose) {
        std::cerr << "[gesturecl] this device's binaries cost more than its builds (" << store_ms << " ms against "
                  << build_ms << "): no more are stored (" << program_cache_.no_store_note(device_key).string()
                  << ")\n";
      }
    }
  }
  return program;
}

Context::KernelFamily Context::kernel_family() {
  if (family_ >= 0) return KernelFamily(family_);
  KernelFamily f = KernelFamily::Cpu;
  if (const char* v = std::getenv("GESTURECL_KERNEL_FAMILY"); v != nullptr && *v != '\0') {
    const std::string s = v;
    if (s != "cpu" && s != "simt") throw BackendError("GESTURECL_KERNEL_FAMILY='" + s + "': expected 'cpu' or 'simt'");
    f = s == "simt" ? KernelFamily::Simt : KernelFamily::Cpu;
    family_reason_ = "GESTURECL_KERNEL_FAMILY=" + s;
  } else if (device_.type == "GPU") {
    f = KernelFamily::Simt;
    family_reason_ = "a GPU";
  } else if (device_.local_mem_dedicated) {
    f = KernelFamily::Simt;
    family_reason_ = "local memory on chip (CL_LOCAL)";
  } else {
    cl_int err = CL_SUCCESS;
    cl::Kernel probe(program({"smoke.cl"}), "smoke_axpy", &err);
    cl_check(err, "clCreateKernel", "smoke_axpy");
    std::size_t multiple = 1;
    cl_check(probe.getWorkGroupInfo(device_.device, CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE, &multiple),
             "clGetKernelWorkGroupInfo(CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE)", "smoke_axpy");
    if (multiple >= 32) f = KernelFamily::Simt;
    family_reason_ = "local memory in global memory, work-groups preferred in multiples of " + std::to_string(multiple);
  }
  family_ = int(f);
  return f;
}

Context::KernelFamily Context::gemm_family() {
  const KernelFamily device_family = kernel_family();
  const char* forced = std::getenv("GESTURECL_KERNEL_FAMILY");
  if (forced != nullptr && *forced != '\0') return device_family;
  if (const auto tuned = tuning_.get("gemm.family")) return *tuned == "simt" ? KernelFamily::Simt : KernelFamily::Cpu;
  return device_family;
}

int Context::batchnorm_features_per_item() {
  const char* forced = std::getenv("GESTURECL_KERNEL_FAMILY");
  const auto tuned = tuning_.get("batchnorm.features_per_item");
  if (tuned && (forced == nullptr || *forced == '\0')) return std::stoi(*tuned);
  return kernel_family() == KernelFamily::Simt ? 1 : 16;
}

Context::RecurrentSteps Context::recurrent_steps(TileUser user) {
  const char* forced = std::getenv("GESTURECL_KERNEL_FAMILY");
  const auto tuned = tuning_.get(user == TileUser::Gru ? "gru.steps" : "lstm.steps");
  if (tuned && (forced == nullptr || *forced == '\0')) {
    return *tuned == "fused" ? RecurrentSteps::Fused : *tuned == "simt" ? RecurrentSteps::Simt : RecurrentSteps::Gemm;
  }
  return kernel_family() == KernelFamily::Simt ? RecurrentSteps::Simt : RecurrentSteps::Fused;
}

bool Context::timestamps_usable() {
  if (timestamps_usable_ >= 0) return timestamps_usable_ == 1;
  const char* ignore = std::getenv("GESTURECL_IGNORE_TIMESTAMPS");
  if (ignore != nullptr && *ignore != '\0' && std::string(ignore) != "0") {
    timestamps_usable_ = 0;
    return false;
  }
  // Enough work per launch to take measurable time on any device.
  const cl::Program probe = build_source("timestamp probe", R"(
    __kernel void timestamp_probe(__global float* x) {
      const int i = get_global_id(0);
      float v = x[i];
      for (int k = 0; k < 64; ++k) v = v * 0.999f + 0.5f;
      x[i] = v;
    })");
  cl_int err = CL_SUCCESS;
  cl::Kernel kernel(probe, "timestamp_probe", &err);
  cl_check(err, "clCreateKernel", "timestamp_probe");
  const std::size_t n = 1 << 16;
  cl::Buffer buffer(context_, CL_MEM_READ_WRITE, n * sizeof(float), nullptr, &err);
  cl_check(err, "clCreateBuffer", "timestamp probe");
  cl_check(queue_.enqueueFillBuffer(buffer, 0.0f, 0, n * sizeof(float)), "clEnqueueFillBuffer");
  cl_check(kernel.setArg(0, buffer), "clSetKernelArg", "timestamp_probe");
  cl::Event first, second;
  cl_check(queue_.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(n), cl::NullRange,
                                       nullptr, &first),
           "clEnqueueNDRangeKernel", "timestamp_probe");
  cl_check(queue_.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(n), cl::NullRange,
                                       nullptr, &second),
           "clEnqueueNDRangeKernel", "timestamp_probe");
  finish();
  cl_ulong t[4] = {0, 0, 0, 0};
  const bool read = first.getProfilingInfo(CL_PROFILING_COMMAND_START, &t[0]) == CL_SUCCESS &&
                    first.getProfilingInfo(CL_PROFILING_COMMAND_END, &t[1]) == CL_SUCCESS &&
                    second.getProfilingInfo(CL_PROFILING_COMMAND_START, &t[2]) == CL_SUCCESS &&
                    second.getProfilingInfo(CL_PROFILING_COMMAND_END, &t[3]) == CL_SUCCESS;
  timestamps_usable_ = read && gesturecl::timestamps_usable(t[0], t[1], t[2], t[3]) ? 1 : 0;
  return timestamps_usable_ == 1;
}

void Context::finish() const {
  count_host_wait();
  cl_check(queue_.finish(), "clFinish");
}

namespace {
std::string gib(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f GiB", double(bytes) / double(1ull << 30));
  return text;
}
}  // namespace

std::shared_ptr<Context::Allocation> Context::reserve(std::uint64_t bytes) {
  if (device_.max_alloc_bytes != 0 && bytes > device_.max_alloc_bytes) {
    throw BackendError("a device buffer of " + gib(bytes) + " is larger than " + device_.device_name +
                       "'s largest allocation (" + gib(device_.max_alloc_bytes) +
                       ", CL_DEVICE_MAX_MEM_ALLOC_SIZE): the sizes asked for (the config's, or the input's) are too large for "
                       "this device");
  }
  const std::uint64_t live = memory_->live.fetch_add(bytes) + bytes;
  if (device_.global_mem_bytes != 0 && live > device_.global_mem_bytes) {
    memory_->live -= bytes;
    throw BackendError("a device buffer of " + gib(bytes) + " would take the memory in use to " + gib(live) + ", past " +
                       device_.device_name + "'s " + gib(device_.global_mem_bytes) +
                       " (CL_DEVICE_GLOBAL_MEM_SIZE): the sizes asked for (the config's, or the input's) are too large "
                       "for this device");
  }
  for (std::uint64_t peak = memory_->peak; live > peak && !memory_->peak.compare_exchange_weak(peak, live);) {
  }
  return std::make_shared<Allocation>(memory_, bytes);
}

}  // namespace gesturecl
