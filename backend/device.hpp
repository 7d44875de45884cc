// OpenCL device discovery and selection.
//
// Discovery walks every platform the ICD loader knows and skips platforms that report no
// devices. Devices are numbered the way `gesturecl devices` prints them: a flat index over all
// listed devices, and (platform, device) indices where the platform index counts only platforms
// that have devices.
//
// A selection string (from --device or GESTURECL_DEVICE) is one of
//   "1"        the flat index,
//   "0:1"      platform index : device index,
//   "nvidia"   a case-insensitive substring of the platform or the device name, or of their
//              version strings ("OpenCL 3.0 PoCL 3.1": "pocl"), or a type as a whole word
//              ("gpu", "cpu", "accelerator"); of several matches, the one the default rule
//              below prefers (a simulator only when nothing else matches).
// An empty selection picks the default (default_device): a real device before a simulator
// (oclgrind reports itself as a GPU; it is chosen only when named), then a GPU before an
// accelerator before a CPU, then a device with fp64 before one without, then the first by
// platform name and device name. The ICD loader's order (the file names in its vendors folder)
// decides nothing, so renaming .icd files does not change the default.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "backend/opencl.hpp"

namespace gesturecl {

struct DeviceInfo {
  int flat_index = 0;
  int platform_index = 0;
  int device_index = 0;

  std::string platform_name;
  std::string platform_version;
  std::string device_name;
  std::string device_version;     // "OpenCL 1.2 pocl ..."
  std::string driver_version;
  std::string opencl_c_version;   // "OpenCL C 1.2 ..."
  std::string type;               // "CPU", "GPU", "accelerator", "default" or "other"

  std::uint32_t compute_units = 0;
  std::uint64_t global_mem_bytes = 0;
  std::uint64_t local_mem_bytes = 0;
  bool local_mem_dedicated = false;  // CL_DEVICE_LOCAL_MEM_TYPE is CL_LOCAL (on-chip), not CL_GLOBAL
  std::uint64_t max_alloc_bytes = 0;
  std::size_t max_work_group_size = 0;
  std::vector<std::size_t> max_work_item_sizes;
  std::uint32_t mem_base_addr_align_bits = 0;  // sub-buffer origins must be multiples of this
  bool fp64 = false;  // cl_khr_fp64 or a double FP config: kernels never assume it
  bool simulator = false;  // oclgrind: a simulator, never the default
  // CL_DEVICE_NATIVE_VECTOR_WIDTH_FLOAT: floats per SIMD register (PoCL: 8 with AVX2, 16 with
  // AVX-512; GPUs 1). It picks the register tiles of the GEMM and the fused recurrent steps
  // (Context::wide_vectors).
  std::uint32_t native_float_width = 1;
  // CL_FP_FMA in CL_DEVICE_SINGLE_FP_CONFIG: the device fuses a multiply-add in hardware. Where
  // it does not (Mesa's llvmpipe), an OpenCL fma() is emulated in software, and the kernels'
  // multiply-adds take mad() instead (Context, GESTURECL_FMA).
  bool fp32_fma = false;
  // PoCL's CPU device, which compiles kernels with clang to the host's code: there
  // __builtin_prefetch becomes a prefetch instruction (PoCL's OpenCL prefetch() is a no-op),
  // and the LSTM's fused steps prefetch their update's operands (Context,
  // GESTURECL_NATIVE_PREFETCH; rnn.cl, RNN_PREFETCH). Elsewhere (SPIR-V paths, GPU compilers)
  // the builtin is not assumed to exist.
  bool native_prefetch = false;

  cl::Platform platform;
  cl::Device device;

  std::string label() const;  // "[0] 0:0 Portable Computing Language / pthread-..."
};

// Every device of every platform that has devices. Empty when no OpenCL platform is installed.
std::vector<DeviceInfo> list_devices();

// The device a selection string names (see the top of this file). Throws DeviceSelectionError
// naming the selection and listing the available devices when nothing matches, and saying that
// no OpenCL platform is installed when there is none.
DeviceInfo select_device(const std::string& selection);

// select_device of the selection if it is not empty, else of $GESTURECL_DEVICE, else the default.
DeviceInfo select_device_from_env(const std::string& selection = "");

// The devices whose platform or device name or version string contains selection
// (case-insensitive), or whose type is selection ("gpu", "cpu", "accelerator"), in listing order.
std::vector<DeviceInfo> matching_devices(const std::vector<DeviceInfo>& devices, const std::string& selection);

// The device of the local_rank-th process on a machine in data-parallel training (the selection,
// or $GESTURECL_DEVICE, as for select_device_from_env): an index or platform:device names one
// device for every rank; a name or type ("gpu") takes the matching devices in listing order and
// gives rank k the (k mod count)-th, so 4 ranks on a machine with 4 GPUs get one each; an empty
// selection does the same over the devices of the default device's type. Ranks share a device
// when there are more ranks than devices (PoCL's one CPU device: every rank).
DeviceInfo select_device_for_rank(const std::string& selection, int local_rank);

// The same two rules over a given list (the tests give made-up devices).
DeviceInfo select_device_among(const std::vector<DeviceInfo>& devices, const std::string& selection);
DeviceInfo select_device_for_rank_among(const std::vector<DeviceInfo>& devices, const std::string& selection,
                                        int local_rank);

// The default choice among devices (the rule at the top of this file) and, in words, why.
// devices must not be empty.
struct DefaultDevice {
  std::size_t index = 0;
  std::string reason;  // "the only GPU", "no GPU or accelerator; of 2 CPU devices, ..."
};
DefaultDevice default_device(const std::vector<DeviceInfo>& devices);
std::size_t default_device_index(const std::vector<DeviceInfo>& devices);  // default_device().index

// Whether a platform or device of these names is a simulator (oclgrind).
bool is_simulator(const std::string& platform_name, const std::string& device_name);

// A human-readable listing, one line per device, for error messages.
std::string describe_devices(const std::vector<DeviceInfo>& devices);

}  // namespace gesturecl
