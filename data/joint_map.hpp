// A joint map: from a skeleton's joint names to the model's 21 joints (data/model_skeleton.hpp).
// Maps live in configs/joint_maps/*.toml (read by train/config.hpp): per model joint a list of
// candidate names, the first one the skeleton has wins (so one map covers files that name
// fingertips as joints or as BVH end sites). A skeleton with fewer fingers maps several
// fingertips onto the same joint; its map file says so.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "data/model_skeleton.hpp"
#include "data/motion.hpp"

namespace gesturecl::data {

struct JointMap {
  std::string name;    // "cmu"
  std::string source;  // the file it came from (for errors)
  std::string root;    // the root joint, locked at the origin (§3.1)
  double scale = 1.0;  // positions are multiplied by it to give centimetres (every map's unit)
  int hold_frames = 0; // the take's first frames are replaced by the pose of frame hold_frames
                       // (CMU's conversions start with a T-pose frame)
  std::array<std::vector<std::string>, kModelJoints> joints;  // candidates per model joint
};

// clip -> (frames, 63): x, y, z of the 21 model joints per frame, scaled. A model joint none of
// whose candidates the skeleton has is an error naming the motion file, the map, the model
// joint and the candidates.
std::vector<float> apply_joint_map(const MotionClip& clip, const JointMap& map, const std::string& motion_path);

}  // namespace gesturecl::data
