#include "train/provenance.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "build_info.hpp"
#include "io/atomic_file.hpp"
#include "config/model_skeleton.hpp"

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

std::vector<double> rest_bone_lengths(const data::DatasetCache& cache) {
  const std::vector<int> parents = config::model_joint_parents();
  std::vector<double> out(parents.size(), 0.0);
  for (size_t j = 0; j < parents.size(); ++j) {
    std::vector<double> l;
    for (const data::PreparedTake& t : cache.takes)
      for (int f = 0; f < t.frames; f += 5) {
        const float* p = &t.motion[size_t(f) * 63];
        double s = 0;
        for (int c = 0; c < 3; ++c) {
          const double d = p[j * 3 + size_t(c)] - (parents[j] < 0 ? 0.0 : p[size_t(parents[j]) * 3 + size_t(c)]);
          s += d * d;
        }
        l.push_back(std::sqrt(s));
      }
    if (l.empty()) continue;
    std::nth_element(l.begin(), l.begin() + long(l.size() / 2), l.end());
    out[j] = l[l.size() / 2];
  }
  return out;
}

nlohmann::json training_provenance(const DeviceInfo& device, const std::string& cache_dir, const data::DatasetCache& cache,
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
                       {"index_fnv1a64", fnv1a64_hex(io::read_small_file(index, "the dataset index"))},
                       {"takes", cache.takes.size()},
                       {"seconds", frames / 100.0}}},
          {"skeleton", {{"bone_lengths_cm", rest_bone_lengths(cache)},
                        {"from", "the median over every 5th frame of the dataset of each bone (parent to joint)"}}}};
}

}  // namespace gesturecl::train
