// The TOML configuration (configs/paper.toml is the reference file; toml++ parses it). A file
// states only what it changes: every key has a built-in default, the paper's
// (nn/network_config.hpp). Unknown tables or keys, values of the wrong type and values out of
// range are refused with ConfigError naming the file, the line and the key.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "data/features.hpp"
#include "data/joint_map.hpp"
#include "nn/network_config.hpp"

namespace gesturecl::train {

// [data]: how `gesturecl prepare` reads a dataset folder.
struct DataConfig {
  std::string joint_map = "synthetic";  // a name (configs/joint_maps/NAME.toml) or a .toml path
  float length_tolerance = 0.5f;        // seconds audio and motion may differ
  int validation_segments = 13;         // §4.2: 13 random 30 s segments without overlap
  float validation_seconds = 30.0f;
  std::string annotation_tier;          // ELAN tier / ANVIL track; empty: auto
};

// [skeleton]: which of the 21 model joints feed the phase classifier and the displacement
// discriminator, and the (fingertip, wrist) pairs of the finger penalty (eq. 5), by name.
struct SkeletonConfig {
  std::vector<int> arm_joints = data::arm_joints();     // model joint indices
  std::vector<int> finger_pairs = data::finger_wrist_pairs();  // (tip, wrist) flattened
};

struct Config {
  nn::NetworksConfig networks;
  SkeletonConfig skeleton;
  data::FeatureConfig features;
  DataConfig data;
  std::uint64_t seed = 1;
  std::string text;    // the file's text, kept in checkpoints
  std::string source;  // the file name, or "<defaults>"
};

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads and checks a config file. Besides each value, the sizes must agree: the classifier's
// inputs are 3 x the arm joints + 1 (F0), the displacement discriminator's 3 x the arm joints,
// the motion discriminator's the generator's outputs + speech features, the minibatch
// discriminator's features the generator's outputs.
Config load_config(const std::string& path);
// The same from text; source names it in errors.
Config parse_config(const std::string& text, const std::string& source);
// The built-in defaults (the paper's settings).
Config default_config();

// A joint map file (configs/joint_maps/*.toml): name, root, scale and a [joints] table that maps
// each of the 21 model joints to a name or a list of candidate names. Every model joint must be
// there; unknown keys are refused.
data::JointMap load_joint_map(const std::string& path);
// The joint map a config names: a path (relative to the config's folder), or a name looked up
// as joint_maps/NAME.toml beside the config, then in the source tree's configs/.
std::string joint_map_path(const Config& config, const std::string& name_or_path);

}  // namespace gesturecl::train
