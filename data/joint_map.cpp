#include "data/joint_map.hpp"

namespace gesturecl::data {

std::vector<float> apply_joint_map(const MotionClip& clip, const config::JointMap& map, const std::string& motion_path) {
  std::array<int, config::kModelJoints> index{};
  for (int m = 0; m < config::kModelJoints; ++m) {
    index[size_t(m)] = -1;
    for (const std::string& name : map.joints[size_t(m)]) {
      index[size_t(m)] = clip.skeleton.find(name);
      if (index[size_t(m)] >= 0) break;
    }
    if (index[size_t(m)] < 0) {
      std::string wanted;
      for (const std::string& n : map.joints[size_t(m)]) wanted += (wanted.empty() ? "'" : ", '") + n + "'";
      std::string have;
      for (size_t j = 0; j < clip.skeleton.names.size() && j < 60; ++j) have += (j ? ", " : "") + clip.skeleton.names[j];
      throw DataError(motion_path + ": the joint map '" + map.name + "' (" + map.source + ") needs " +
                      (wanted.empty() ? "a joint" : wanted) + " for " + config::model_joint_names()[size_t(m)] +
                      ", which the skeleton lacks; it has: " + have);
    }
  }
  std::vector<float> out(size_t(clip.frames) * config::kModelJoints * 3);
  for (int f = 0; f < clip.frames; ++f)
    for (int m = 0; m < config::kModelJoints; ++m) {
      const auto p = clip.at(f, index[size_t(m)]);
      for (int c = 0; c < 3; ++c) out[(size_t(f) * config::kModelJoints + m) * 3 + size_t(c)] = static_cast<float>(p[size_t(c)] * map.scale);
    }
  return out;
}

}  // namespace gesturecl::data
