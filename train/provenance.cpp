#include "train/provenance.hpp"

#include <filesystem>
#include <iomanip>
#include <sstream>

#include "build_info.hpp"
#include "data/atomic_file.hpp"

namespace gesturecl::train {

std::string build_version() { return GESTURECL_BUILD_VERSION; }
std::string build_commit() { return GESTURECL_BUILD_COMMIT; }

std::string fnv1a64_hex(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  std::ostringstream o;
  o << std::hex << std::setw(16) << std::setfill('0') << h;
  return o.str();
}

nlohmann::json training_provenance(const DeviceInfo& device, const std::string& cache_dir, const DatasetCache& cache,
                                   int ranks) {
  namespace fs = std::filesystem;
  const std::string index = (fs::path(cache_dir) / "dataset.json").string();
  long frames = 0;
  for (const data::PreparedTake& t : cache.takes) frames += t.frames;
  return {{"gesturecl_version", build_version()},
          {"gesturecl_commit", build_commit()},
          {"device", device.device_name},
          {"device_type", device.type},
          {"device_version", device.device_version},
          {"driver_version", device.driver_version},
          {"platform", device.platform_name + " (" + device.platform_version + ")"},
          {"ranks", ranks},
          {"dataset", {{"path", fs::absolute(cache_dir).string()},
                       {"index_fnv1a64", fnv1a64_hex(data::read_small_file(index, "the dataset index"))},
                       {"takes", cache.takes.size()},
                       {"seconds", frames / 100.0}}}};
}

}  // namespace gesturecl::train
