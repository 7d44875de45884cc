// A joint map: from a skeleton's joint names to the model's 21 joints (config/model_skeleton.hpp).
// Maps live in configs/joint_maps/*.toml (config/joint_map.hpp, read by config/config.hpp): per model joint a list of
// candidate names, the first one the skeleton has wins (so one map covers files that name
// fingertips as joints or as BVH end sites). A skeleton with fewer fingers maps several
// fingertips onto the same joint; its map file says so.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "config/joint_map.hpp"
#include "data/motion.hpp"

namespace gesturecl::data {

// clip -> (frames, 63): x, y, z of the 21 model joints per frame, scaled. A model joint none of
// whose candidates the skeleton has is an error naming the motion file, the map, the model
// joint and the candidates.
std::vector<float> apply_joint_map(const MotionClip& clip, const config::JointMap& map, const std::string& motion_path);

}  // namespace gesturecl::data
