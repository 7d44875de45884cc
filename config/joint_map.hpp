// A joint map: from a skeleton's joint names to the model's 21 joints (config/model_skeleton.hpp),
// as configs/joint_maps/*.toml give it (config/config.hpp reads them; data/joint_map.hpp applies
// one to a motion).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "config/model_skeleton.hpp"

namespace gesturecl::config {

struct JointMap {
  std::string name;    // "cmu"
  std::string source;  // the file it came from (for errors)
  std::string root;    // the root joint, locked at the origin (§3.1)
  double scale = 1.0;  // positions are multiplied by it to give centimetres (every map's unit)
  int hold_frames = 0; // the take's first frames are replaced by the pose of frame hold_frames
                       // (CMU's conversions start with a T-pose frame)
  std::array<std::vector<std::string>, kModelJoints> joints;  // candidates per model joint
};

}  // namespace gesturecl::config
