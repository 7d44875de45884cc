#include "backend/device.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <sstream>
#include <tuple>

#include "backend/error.hpp"

namespace gesturecl {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Info strings from drivers often carry a trailing NUL or spaces.
std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\0' || std::isspace(static_cast<unsigned char>(s.back())))) {
    s.pop_back();
  }
  size_t start = 0;
  while (start < s.size() && std::isspace(static_cast<unsigned char>(s[start]))) ++start;
  return s.substr(start);
}

template <cl_platform_info Name>
std::string platform_string(const cl::Platform& p) {
  std::string value;
  cl_check(p.getInfo(Name, &value), "clGetPlatformInfo");
  return trim(value);
}

template <cl_device_info Name, typename T>
T device_value(const cl::Device& d) {
  T value{};
  cl_check(d.getInfo(Name, &value), "clGetDeviceInfo");
  return value;
}

template <cl_device_info Name>
std::string device_string(const cl::Device& d) {
  return trim(device_value<Name, std::string>(d));
}

std::string type_name(cl_device_type t) {
  if (t & CL_DEVICE_TYPE_GPU) return "GPU";
  if (t & CL_DEVICE_TYPE_CPU) return "CPU";
  if (t & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  if (t & CL_DEVICE_TYPE_DEFAULT) return "default";
  return "other";
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// "platform:device", both numbers.
bool is_platform_device(const std::string& s) {
  const size_t colon = s.find(':');
  return colon != std::string::npos && all_digits(s.substr(0, colon)) && all_digits(s.substr(colon + 1));
}

DeviceInfo describe(const cl::Platform& platform, const cl::Device& device) {
  DeviceInfo info;
  info.platform = platform;
  info.device = device;
  info.platform_name = platform_string<CL_PLATFORM_NAME>(platform);
  info.platform_version = platform_string<CL_PLATFORM_VERSION>(platform);
  info.device_name = device_string<CL_DEVICE_NAME>(device);
  info.device_version = device_string<CL_DEVICE_VERSION>(device);
  info.driver_version = device_string<CL_DRIVER_VERSION>(device);
  info.opencl_c_version = device_string<CL_DEVICE_OPENCL_C_VERSION>(device);
  info.type = type_name(device_value<CL_DEVICE_TYPE, cl_device_type>(device));
  info.compute_units = device_value<CL_DEVICE_MAX_COMPUTE_UNITS, cl_uint>(device);
  info.global_mem_bytes = device_value<CL_DEVICE_GLOBAL_MEM_SIZE, cl_ulong>(device);
  info.local_mem_bytes = device_value<CL_DEVICE_LOCAL_MEM_SIZE, cl_ulong>(device);
  info.local_mem_dedicated = device_value<CL_DEVICE_LOCAL_MEM_TYPE, cl_device_local_mem_type>(device) == CL_LOCAL;
  info.max_alloc_bytes = device_value<CL_DEVICE_MAX_MEM_ALLOC_SIZE, cl_ulong>(device);
  info.max_work_group_size = device_value<CL_DEVICE_MAX_WORK_GROUP_SIZE, size_t>(device);
  info.max_work_item_sizes = device_value<CL_DEVICE_MAX_WORK_ITEM_SIZES, std::vector<size_t>>(device);
  info.mem_base_addr_align_bits = device_value<CL_DEVICE_MEM_BASE_ADDR_ALIGN, cl_uint>(device);
  info.native_float_width = device_value<CL_DEVICE_NATIVE_VECTOR_WIDTH_FLOAT, cl_uint>(device);
  info.fp32_fma =
      (device_value<CL_DEVICE_SINGLE_FP_CONFIG, cl_device_fp_config>(device) & CL_FP_FMA) != 0;
  // A device has fp64 when it reports a double FP config (OpenCL 1.2) or the extension.
  const auto double_config = device_value<CL_DEVICE_DOUBLE_FP_CONFIG, cl_device_fp_config>(device);
  const std::string extensions = device_string<CL_DEVICE_EXTENSIONS>(device);
  info.fp64 = double_config != 0 || extensions.find("cl_khr_fp64") != std::string::npos;
  info.simulator = is_simulator(info.platform_name, info.device_name);
  info.native_prefetch = info.platform_name == "Portable Computing Language" && info.type == "CPU";
  return info;
}

}  // namespace

std::string DeviceInfo::label() const {
  std::ostringstream out;
  out << "[" << flat_index << "] " << platform_index << ":" << device_index << " " << platform_name
      << " / " << device_name << " (" << type << ")";
  return out.str();
}

std::vector<DeviceInfo> list_devices() {
  std::vector<cl::Platform> platforms;
  const cl_int err = cl::Platform::get(&platforms);
  // The ICD loader answers CL_PLATFORM_NOT_FOUND_KHR (-1001) when no driver is installed.
  if (err == -1001 || (err == CL_SUCCESS && platforms.empty())) return {};
  cl_check(err, "clGetPlatformIDs");

  std::vector<DeviceInfo> result;
  int platform_index = 0;
  for (const cl::Platform& platform : platforms) {
    std::vector<cl::Device> devices;
    const cl_int derr = platform.getDevices(CL_DEVICE_TYPE_ALL, &devices);
    if (derr == CL_DEVICE_NOT_FOUND || devices.empty()) continue;  // skip empty platforms
    cl_check(derr, "clGetDeviceIDs");
    int device_index = 0;
    for (const cl::Device& device : devices) {
      DeviceInfo info = describe(platform, device);
      info.flat_index = static_cast<int>(result.size());
      info.platform_index = platform_index;
      info.device_index = device_index++;
      result.push_back(std::move(info));
    }
    ++platform_index;
  }
  return result;
}

bool is_simulator(const std::string& platform_name, const std::string& device_name) {
  return lower(platform_name).find("oclgrind") != std::string::npos ||
         lower(device_name).find("oclgrind") != std::string::npos;
}

namespace {

int type_rank(const std::string& type) {
  if (type == "GPU") return 0;
  if (type == "accelerator") return 1;
  if (type == "CPU") return 2;
  return 3;
}

std::string plural(std::size_t n, const std::string& what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

}  // namespace

DefaultDevice default_device(const std::vector<DeviceInfo>& devices) {
  if (devices.empty()) throw DeviceSelectionError("no OpenCL device to choose a default from");
  std::vector<std::size_t> pool;
  for (std::size_t i = 0; i < devices.size(); ++i) {
    if (!devices[i].simulator) pool.push_back(i);
  }
  std::string reason;
  const std::size_t simulators = devices.size() - pool.size();
  if (pool.empty()) {
    for (std::size_t i = 0; i < devices.size(); ++i) pool.push_back(i);
    reason = "only simulators are installed; ";
  } else if (simulators > 0) {
    reason = "skipping " + plural(simulators, "simulator") + " (chosen only when named); ";
  }
  // The best kind of device present.
  int best_type = 3;
  for (std::size_t i : pool) best_type = std::min(best_type, type_rank(devices[i].type));
  std::vector<std::size_t> of_type;
  for (std::size_t i : pool) {
    if (type_rank(devices[i].type) == best_type) of_type.push_back(i);
  }
  const std::string type = devices[of_type[0]].type;
  if (best_type == 1) reason += "no GPU; ";
  if (best_type >= 2) reason += "no GPU or accelerator; ";
  if (of_type.size() == 1) return {of_type[0], reason + "the only " + type + " device"};

  reason += "of " + plural(of_type.size(), type + " device") + ", ";
  std::vector<std::size_t> with_fp64;
  for (std::size_t i : of_type) {
    if (devices[i].fp64) with_fp64.push_back(i);
  }
  if (with_fp64.size() == 1) return {with_fp64[0], reason + "the only one with fp64"};
  std::vector<std::size_t>& ties = with_fp64.empty() ? of_type : with_fp64;
  if (!with_fp64.empty() && with_fp64.size() < of_type.size()) reason += "of those with fp64, ";
  const auto key = [&](std::size_t i) {
    return std::make_tuple(lower(devices[i].platform_name), lower(devices[i].device_name), i);
  };
  const std::size_t first =
      *std::min_element(ties.begin(), ties.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  return {first, reason + "the first by platform and device name"};
}

std::size_t default_device_index(const std::vector<DeviceInfo>& devices) {
  return default_device(devices).index;
}

std::string describe_devices(const std::vector<DeviceInfo>& devices) {
  if (devices.empty()) return "  (none)\n";
  std::string out;
  for (const DeviceInfo& d : devices) out += "  " + d.label() + "\n";
  return out;
}

std::vector<DeviceInfo> matching_devices(const std::vector<DeviceInfo>& devices, const std::string& selection) {
  const std::string needle = lower(selection);
  std::vector<DeviceInfo> matches;
  for (const DeviceInfo& info : devices) {
    // The names, and the version strings, where drivers name themselves ("OpenCL 3.0 PoCL 3.1",
    // "OpenCL 3.0 CUDA"): PoCL's platform is called "Portable Computing Language". The type
    // ("gpu", "cpu", "accelerator") matches as a whole word.
    if (lower(info.platform_name).find(needle) != std::string::npos ||
        lower(info.device_name).find(needle) != std::string::npos ||
        lower(info.platform_version).find(needle) != std::string::npos ||
        lower(info.device_version).find(needle) != std::string::npos || lower(info.type) == needle) {
      matches.push_back(info);
    }
  }
  return matches;
}

DeviceInfo select_device_among(const std::vector<DeviceInfo>& devices, const std::string& selection) {
  if (devices.empty()) {
    throw DeviceSelectionError(
        "no OpenCL platform with a device is installed (the ICD loader found none); install a "
        "driver such as pocl-opencl-icd (scripts/install-deps.sh does), or check OCL_ICD_VENDORS");
  }
  if (selection.empty()) return devices[default_device_index(devices)];

  const auto fail = [&]() -> DeviceSelectionError {
    return DeviceSelectionError("no OpenCL device matches the selection '" + selection +
                                "' (an index, platform:device, or part of a platform or device "
                                "name, or a type: gpu, cpu, accelerator); available devices:\n" +
                                describe_devices(devices));
  };

  if (all_digits(selection)) {
    const unsigned long index = std::strtoul(selection.c_str(), nullptr, 10);
    if (index >= devices.size()) throw fail();
    return devices[index];
  }
  if (is_platform_device(selection)) {
    const size_t colon = selection.find(':');
    const int p = std::atoi(selection.substr(0, colon).c_str());
    const int d = std::atoi(selection.substr(colon + 1).c_str());
    for (const DeviceInfo& info : devices) {
      if (info.platform_index == p && info.device_index == d) return info;
    }
    throw fail();
  }
  const std::vector<DeviceInfo> matches = matching_devices(devices, selection);
  if (matches.empty()) throw fail();
  // Several matches: the one the default rule prefers, not the ICD loader's first.
  return matches[default_device(matches).index];
}

DeviceInfo select_device(const std::string& selection) { return select_device_among(list_devices(), selection); }

DeviceInfo select_device_for_rank_among(const std::vector<DeviceInfo>& devices, const std::string& sel,
                                        int local_rank) {
  const DeviceInfo first = select_device_among(devices, sel);  // and the errors of a selection that matches nothing
  const bool one = !sel.empty() && (all_digits(sel) || is_platform_device(sel));
  if (one || local_rank < 0) return first;
  std::vector<DeviceInfo> candidates;
  for (const DeviceInfo& d : sel.empty() ? devices : matching_devices(devices, sel)) {
    // Of the kind the one-process rule chose: no simulator beside real devices; with an empty
    // selection, the default device's type.
    if (d.simulator == first.simulator && (!sel.empty() || d.type == first.type)) candidates.push_back(d);
  }
  return candidates[size_t(local_rank) % candidates.size()];  // first is among them
}

DeviceInfo select_device_for_rank(const std::string& selection, int local_rank) {
  const char* env = std::getenv("GESTURECL_DEVICE");
  const std::string sel = !selection.empty() ? selection : env ? std::string(env) : std::string();
  return select_device_for_rank_among(list_devices(), sel, local_rank);
}

DeviceInfo select_device_from_env(const std::string& selection) {
  if (!selection.empty()) return select_device(selection);
  const char* env = std::getenv("GESTURECL_DEVICE");
  return select_device(env ? std::string(env) : std::string());
}

}  // namespace gesturecl
