#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "app/command.hpp"
#include "io/resources.hpp"
#include "backend/context.hpp"
#include "tune/tuning_file.hpp"
#include "backend/device.hpp"
#include "backend/error.hpp"

namespace gesturecl::app {

namespace {
std::string gib(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f GiB", static_cast<double>(bytes) / (1024.0 * 1024 * 1024));
  return text;
}
std::string kib(std::uint64_t bytes) { return std::to_string(bytes / 1024) + " KiB"; }
}  // namespace

namespace {
int run_devices(const GlobalOptions& global) {
  const std::vector<DeviceInfo> devices = list_devices();
  if (devices.empty()) {
    std::cerr << "gesturecl: no OpenCL platform with a device is installed; install a driver "
                 "such as pocl-opencl-icd (scripts/install-deps.sh does)\n";
    return 1;
  }
  const DefaultDevice choice = default_device(devices);
  const std::size_t default_index = choice.index;
  int last_platform = -1;
  for (const DeviceInfo& d : devices) {
    if (d.platform_index != last_platform) {
      std::cout << "platform " << d.platform_index << ": " << d.platform_name << " ("
                << d.platform_version << ")\n";
      last_platform = d.platform_index;
    }
    std::cout << "  [" << d.flat_index << "] " << d.platform_index << ":" << d.device_index << "  "
              << d.device_name << (static_cast<std::size_t>(d.flat_index) == default_index ? "  (default)" : "")
              << "\n"
              << "      " << d.type << ", " << d.device_version << ", " << d.opencl_c_version
              << ", driver " << d.driver_version << "\n"
              << "      " << d.compute_units << " compute units, " << gib(d.global_mem_bytes)
              << " global memory (max allocation " << gib(d.max_alloc_bytes) << "), "
              << kib(d.local_mem_bytes) << " local memory, max work-group "
              << d.max_work_group_size << ", fp64 " << (d.fp64 ? "yes" : "no")
              << ", " << d.native_float_width << " floats a vector register (register tiles: "
              << (d.native_float_width >= 16 ? "wide" : "passes") << "), fused multiply-add "
              << (d.fp32_fma ? "yes (kernels use fma)" : "no (kernels use mad)") << "\n";
  }
  // Resolve the selection the other subcommands would use, so a bad --device or
  // GESTURECL_DEVICE fails here too (with the listing in the message).
  const DeviceInfo selected = select_device_from_env(global.device);
  std::cout << "default: [" << default_index << "], because " << choice.reason << "\n";
  const char* env = std::getenv("GESTURECL_DEVICE");
  const std::string why = !global.device.empty()     ? "--device " + global.device
                          : env != nullptr && *env  ? std::string("GESTURECL_DEVICE=") + env
                                                    : "the default";
  std::cout << "selected: " << selected.label() << " (" << why << ")\n";
  // The tuning file the other commands would use (a bad one fails them, and this, with its name).
  tune::TuningChoice tuning;
  int status = 0;
  try {
    tuning = tune::find_tuning(selected);
    std::cout << "tuning: " << tuning.why << "\n";
    if (!tuning.tuning.empty()) std::cout << "tuned: " << tuning.tuning.describe() << "\n";
  } catch (const std::exception& e) {
    std::cout << "tuning: error: " << e.what() << "\n";
    status = 1;
  }
  try {
    Context ctx(selected, tuning.tuning);
    const Context::KernelFamily family = ctx.kernel_family();
    std::cout << "kernel family: " << Context::family_name(family) << " (" << ctx.kernel_family_reason() << ")\n";
    if (ctx.gemm_family() != family) {
      std::cout << "gemm family: " << Context::family_name(ctx.gemm_family()) << " (tuned: " << ctx.tuning().source
                << ")\n";
    }
    // Where the commands keep the programs they build (backend/program_cache.hpp), and whether
    // this device's are stored there.
    const ProgramCache& cache = ctx.program_cache();
    const std::string device_key = ProgramCache::device_key(selected.platform_name, selected.platform_version,
                                                            selected.device_name, selected.driver_version);
    std::cout << "program cache: " << cache.describe();
    if (!cache.empty() && cache.stores_refused(device_key)) {
      std::cout << " (loaded from, not stored into, for this device: its binaries cost more than its builds, "
                << cache.no_store_note(device_key).string() << ")";
    }
    std::cout << "\n";
  } catch (const std::exception& e) {
    std::cout << "kernel family: not known (" << e.what() << ")\n";
  }
  if (global.verbose) {
    // Where this binary finds what comes with it (io/resources.hpp).
    for (const char* name : {"configs", "scripts"}) {
      try {
        std::cout << name << ": " << io::resource_dir(name) << "\n";
      } catch (const std::exception& e) {
        std::cout << name << ": missing (" << e.what() << ")\n";
      }
    }
    const char* cache = std::getenv("POCL_CACHE_DIR");
    std::cout << "PoCL's kernel cache: " << (cache && *cache ? cache : "$XDG_CACHE_HOME/pocl or ~/.cache/pocl") << "\n";
  }
  return status;
}
}  // namespace

Command add_devices_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand("devices", "List every OpenCL platform and device, and which one is selected");
  return {sub, [&global] { return run_devices(global); }, true};
}

}  // namespace gesturecl::app
