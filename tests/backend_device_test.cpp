// Device discovery and selection: the listing, the three selection forms, bad selections, the
// environment variable, and error names.
#include <gtest/gtest.h>

#include <sstream>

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
  EXPECT_TRUE(same_device(chosen, devices[0])) << part << " chose " << chosen.label();

  std::string platform_part = devices.back().platform_name;
  for (char& c : platform_part) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const DeviceInfo by_platform = select_device(platform_part);
  EXPECT_EQ(by_platform.platform_name, devices.back().platform_name);
}

// The driver's own name, as its version strings give it: "pocl" selects PoCL, whose platform is
// called "Portable Computing Language" (the README's example; issue 17 found it matched nothing).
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
  if (pocl) EXPECT_EQ(select_device("pocl").platform_name, "Portable Computing Language");
}

TEST(Devices, EmptySelectionGivesTheDefault) {
  const auto devices = list_devices();
  EXPECT_TRUE(same_device(select_device(""), devices[default_device_index(devices)]));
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
