// Device discovery and selection: the listing, the three selection forms, bad selections, the
// environment variable, and error names.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <vector>

#include <string>

#include "backend/device.hpp"
#include "backend/error.hpp"
#include "tests/scoped_env.hpp"

namespace gesturecl {
namespace {

using testing::ScopedEnv;

bool same_device(const DeviceInfo& a, const DeviceInfo& b) { return a.device() == b.device(); }

TEST(Devices, ListingIsNumberedAndDescribed) {
  const auto devices = list_devices();
  ASSERT_FALSE(devices.empty()) << "no OpenCL device: the tests need one (PoCL on CI)";
  int last_platform = 0;
  for (size_t i = 0; i < devices.size(); ++i) {
    const DeviceInfo& d = devices[i];
    EXPECT_EQ(d.flat_index, static_cast<int>(i));
    EXPECT_GE(d.platform_index, last_platform);
    last_platform = d.platform_index;
    EXPECT_FALSE(d.platform_name.empty());
    EXPECT_FALSE(d.device_name.empty());
    EXPECT_NE(d.device_version.find("OpenCL"), std::string::npos) << d.device_version;
    EXPECT_GT(d.compute_units, 0u);
    EXPECT_GT(d.global_mem_bytes, 0u);
    EXPECT_GT(d.local_mem_bytes, 0u);
    EXPECT_GT(d.max_work_group_size, 0u);
    EXPECT_GE(d.max_work_item_sizes.size(), 1u);
  }
  EXPECT_LT(default_device_index(devices), devices.size());
}

TEST(Devices, SelectByFlatIndex) {
  const auto devices = list_devices();
  for (const DeviceInfo& d : devices) {
    EXPECT_TRUE(same_device(select_device(std::to_string(d.flat_index)), d)) << d.label();
  }
}

TEST(Devices, SelectByPlatformColonDevice) {
  const auto devices = list_devices();
  for (const DeviceInfo& d : devices) {
    const std::string sel = std::to_string(d.platform_index) + ":" + std::to_string(d.device_index);
    EXPECT_TRUE(same_device(select_device(sel), d)) << sel;
  }
}

TEST(Devices, SelectByCaseInsensitiveNameSubstring) {
  const auto devices = list_devices();
  ASSERT_FALSE(devices.empty());
  // Upper-case part of the first device's name: the first device whose platform or device name
  // contains it (case-insensitively) is chosen.
  std::string part = devices[0].device_name.substr(0, 6);
  for (char& c : part) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const DeviceInfo chosen = select_device(part);
  std::string chosen_name = chosen.device_name + " " + chosen.platform_name;
  for (char& c : chosen_name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  EXPECT_NE(chosen_name.find(part), std::string::npos) << part << " chose " << chosen.label();

  std::string platform_part = devices.back().platform_name;
  for (char& c : platform_part) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const DeviceInfo by_platform = select_device(platform_part);
  EXPECT_EQ(by_platform.platform_name, devices.back().platform_name);
}

// The driver's own name, as its version strings give it: "pocl" selects PoCL, whose platform is
// called "Portable Computing Language" (the docs' example, which once matched nothing).
TEST(Devices, SelectByTheDriversNameInItsVersion) {
  const auto devices = list_devices();
  ASSERT_FALSE(devices.empty());
  // The second word of "OpenCL 3.0 PoCL 3.1 ..." (the first after the version number).
  std::istringstream words(devices[0].platform_version);
  std::string opencl, number, driver;
  words >> opencl >> number >> driver;
  ASSERT_FALSE(driver.empty()) << devices[0].platform_version;
  const DeviceInfo chosen = select_device(driver);
  EXPECT_NE(chosen.platform_version.find(driver), std::string::npos) << driver << " chose " << chosen.label();
  bool pocl = false;
  for (const auto& d : devices) pocl = pocl || d.platform_name == "Portable Computing Language";
  if (pocl) {
    EXPECT_EQ(select_device("pocl").platform_name, "Portable Computing Language");
  }
}

TEST(Devices, EmptySelectionGivesTheDefault) {
  const auto devices = list_devices();
  EXPECT_TRUE(same_device(select_device(""), devices[default_device_index(devices)]));
}

DeviceInfo fake(const std::string& platform, const std::string& name, const std::string& type,
                bool fp64) {
  DeviceInfo d;
  d.platform_name = platform;
  d.device_name = name;
  d.type = type;
  d.fp64 = fp64;
  d.simulator = is_simulator(platform, name);
  return d;
}

TEST(DefaultDevice, PrefersRealDevicesThenGpusThenFp64ThenNamesWhateverTheOrder) {
  const DeviceInfo oclgrind = fake("Oclgrind", "Oclgrind Simulator", "GPU", true);
  const DeviceInfo pocl = fake("Portable Computing Language", "pthread-skylake", "CPU", true);
  const DeviceInfo rusticl = fake("rusticl", "llvmpipe (LLVM 15.0.6, 256 bits)", "CPU", false);
  const DeviceInfo nvidia = fake("NVIDIA CUDA", "NVIDIA H100", "GPU", true);
  EXPECT_TRUE(oclgrind.simulator);
  EXPECT_FALSE(pocl.simulator);

  // Every order of the same drivers (the ICD loader's order follows the .icd file names) gives
  // the same choice.
  const auto choice = [](std::vector<DeviceInfo> list) {
    const DefaultDevice d = default_device(list);
    return list[d.index].device_name;
  };
  std::vector<DeviceInfo> cpus{oclgrind, rusticl, pocl};
  std::sort(cpus.begin(), cpus.end(), [](const DeviceInfo& a, const DeviceInfo& b) { return a.device_name < b.device_name; });
  do {
    EXPECT_EQ(choice(cpus), pocl.device_name);
  } while (std::next_permutation(cpus.begin(), cpus.end(), [](const DeviceInfo& a, const DeviceInfo& b) {
    return a.device_name < b.device_name;
  }));
  EXPECT_EQ(choice({rusticl, pocl, nvidia, oclgrind}), nvidia.device_name);
  EXPECT_EQ(choice({oclgrind, rusticl}), rusticl.device_name);
  EXPECT_EQ(choice({oclgrind}), oclgrind.device_name);  // only a simulator: it is all there is
  // No fp64 anywhere: the first by platform and device name.
  const DeviceInfo other = fake("Another CPU driver", "cpu", "CPU", false);
  EXPECT_EQ(choice({rusticl, other}), other.device_name);
  EXPECT_EQ(choice({other, rusticl}), other.device_name);

  const std::vector<DeviceInfo> three{oclgrind, rusticl, pocl};
  const std::string reason = default_device(three).reason;
  EXPECT_NE(reason.find("simulator"), std::string::npos) << reason;
  EXPECT_NE(reason.find("fp64"), std::string::npos) << reason;
}

// A type selects as a whole word: "gpu" every GPU whatever its name, "cpu" every CPU.
TEST(Devices, SelectByType) {
  std::vector<DeviceInfo> list{fake("Portable Computing Language", "pthread-skylake", "CPU", true),
                               fake("NVIDIA CUDA", "NVIDIA H100", "GPU", true),
                               fake("Oclgrind", "Oclgrind Simulator", "GPU", true)};
  for (size_t i = 0; i < list.size(); ++i) list[i].flat_index = int(i);
  EXPECT_EQ(select_device_among(list, "gpu").device_name, "NVIDIA H100");  // the simulator only when named
  EXPECT_EQ(select_device_among(list, "CPU").device_name, "pthread-skylake");
  EXPECT_EQ(matching_devices(list, "gpu").size(), 2u);
  EXPECT_THROW(select_device_among(list, "accelerator"), DeviceSelectionError);
}

// Data-parallel training: local rank k gets the (k mod count)-th matching device; an index gives
// every rank the same device; an empty selection goes round the default device's type; a
// simulator only when it is what the selection names.
TEST(Devices, EachRankOfAMachineGetsItsOwnDeviceOfTheSelection) {
  std::vector<DeviceInfo> list{fake("Portable Computing Language", "pthread-skylake", "CPU", true),
                               fake("NVIDIA CUDA", "NVIDIA H100 a", "GPU", true),
                               fake("Oclgrind", "Oclgrind Simulator", "GPU", true),
                               fake("NVIDIA CUDA", "NVIDIA H100 b", "GPU", true),
                               fake("NVIDIA CUDA", "NVIDIA H100 c", "GPU", true),
                               fake("NVIDIA CUDA", "NVIDIA H100 d", "GPU", true)};
  for (size_t i = 0; i < list.size(); ++i) list[i].flat_index = int(i);
  const auto name = [&](const std::string& sel, int rank) { return select_device_for_rank_among(list, sel, rank).device_name; };
  EXPECT_EQ(name("gpu", 0), "NVIDIA H100 a");
  EXPECT_EQ(name("gpu", 1), "NVIDIA H100 b");
  EXPECT_EQ(name("gpu", 2), "NVIDIA H100 c");
  EXPECT_EQ(name("gpu", 3), "NVIDIA H100 d");
  EXPECT_EQ(name("gpu", 4), "NVIDIA H100 a");  // more ranks than devices: shared
  EXPECT_EQ(name("", 2), "NVIDIA H100 c");     // the default's type, GPU, without the simulator
  EXPECT_EQ(name("nvidia", 1), "NVIDIA H100 b");
  EXPECT_EQ(name("cpu", 3), "pthread-skylake");
  EXPECT_EQ(name("4", 0), "NVIDIA H100 c");    // an index: every rank the same device
  EXPECT_EQ(name("4", 3), "NVIDIA H100 c");
  EXPECT_EQ(name("oclgrind", 1), "Oclgrind Simulator");
  EXPECT_THROW(name("amd", 0), DeviceSelectionError);
}

// Every selection example docs/commands.md's --device row gives: an index or platform:device picks
// that device when it exists; a name picks a device whose names or versions contain it, or
// fails with the listing when no installed driver has it.
TEST(Devices, EveryExampleTheDocsGive) {
  std::ifstream readme(std::string(GESTURECL_SOURCE_DIR) + "/docs/commands.md");
  ASSERT_TRUE(readme) << "docs/commands.md not found";
  std::string line, row;
  while (std::getline(readme, line)) {
    if (line.rfind("| `--device SEL` |", 0) == 0) row = line;
  }
  ASSERT_FALSE(row.empty()) << "docs/commands.md has no --device row";
  std::vector<std::string> examples;
  for (size_t at = row.find('`', 18); at != std::string::npos; at = row.find('`', at + 1)) {
    const size_t end = row.find('`', at + 1);
    if (end == std::string::npos) break;
    const std::string ex = row.substr(at + 1, end - at - 1);
    at = end;
    if (ex.find(' ') != std::string::npos || ex.find('$') != std::string::npos ||
        ex == "platform:device" || ex.find('.') != std::string::npos) {
      continue;  // prose in backticks (`gesturecl devices`, `$GESTURECL_DEVICE`, `.icd`)
    }
    examples.push_back(ex);
  }
  ASSERT_GE(examples.size(), 5u) << row;
  const auto devices = list_devices();
  const auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  for (const std::string& ex : examples) {
    SCOPED_TRACE("docs/commands.md example --device " + ex);
    const bool index = std::all_of(ex.begin(), ex.end(), ::isdigit);
    const bool pair = !index && ex.find(':') != std::string::npos;
    bool exists = false;
    for (const DeviceInfo& d : devices) {
      if (index) exists = exists || d.flat_index == std::stoi(ex);
      else if (pair) exists = exists || std::to_string(d.platform_index) + ":" + std::to_string(d.device_index) == ex;
      else exists = exists || (lower(d.platform_name + " " + d.device_name + " " + d.platform_version + " " +
                                     d.device_version).find(lower(ex)) != std::string::npos);
    }
    if (!exists) {
      EXPECT_THROW(select_device(ex), DeviceSelectionError);
      continue;
    }
    const DeviceInfo chosen = select_device(ex);
    if (index) {
      EXPECT_EQ(chosen.flat_index, std::stoi(ex));
    }
    if (!index && !pair) {
      EXPECT_NE(lower(chosen.platform_name + " " + chosen.device_name + " " + chosen.platform_version +
                      " " + chosen.device_version).find(lower(ex)),
                std::string::npos)
          << chosen.label();
    }
  }
}

TEST(Devices, BadSelectionListsWhatExists) {
  const auto devices = list_devices();
  for (const std::string bad : {"nosuch-device-xyz", "999", "7:99"}) {
    try {
      select_device(bad);
      ADD_FAILURE() << "selection '" << bad << "' should fail";
    } catch (const DeviceSelectionError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("'" + bad + "'"), std::string::npos) << msg;
      EXPECT_NE(msg.find("available devices"), std::string::npos) << msg;
      for (const DeviceInfo& d : devices) EXPECT_NE(msg.find(d.device_name), std::string::npos) << msg;
    }
  }
}

TEST(Devices, EnvironmentVariableSelectsAndExplicitSelectionWins) {
  const auto devices = list_devices();
  const DeviceInfo& last = devices.back();
  {
    ScopedEnv env("GESTURECL_DEVICE", std::to_string(last.flat_index).c_str());
    EXPECT_TRUE(same_device(select_device_from_env(), last));
    EXPECT_TRUE(same_device(select_device_from_env("0"), devices[0]));
  }
  {
    ScopedEnv env("GESTURECL_DEVICE", "nosuch-device-xyz");
    EXPECT_THROW(select_device_from_env(), DeviceSelectionError);
  }
}

TEST(Errors, OpenClErrorsAreNamed) {
  EXPECT_STREQ(cl_error_name(-54), "CL_INVALID_WORK_GROUP_SIZE");
  EXPECT_STREQ(cl_error_name(-11), "CL_BUILD_PROGRAM_FAILURE");
  EXPECT_STREQ(cl_error_name(-1001), "CL_PLATFORM_NOT_FOUND_KHR");
  EXPECT_STREQ(cl_error_name(-12345), "CL_UNKNOWN_ERROR");
  try {
    cl_check(-54, "clEnqueueNDRangeKernel", "gemm_nn");
    ADD_FAILURE() << "cl_check should throw";
  } catch (const ClError& e) {
    EXPECT_EQ(e.code(), -54);
    EXPECT_STREQ(e.what(), "clEnqueueNDRangeKernel: CL_INVALID_WORK_GROUP_SIZE (-54) [gemm_nn]");
  }
  EXPECT_NO_THROW(cl_check(0, "clFinish"));
}

}  // namespace
}  // namespace gesturecl
