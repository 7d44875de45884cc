// The TOML configuration (configs/paper.toml is the reference file; toml++ parses it). A file
// states only what it changes: every key has a built-in default, the paper's
// (nn/network_config.hpp). Unknown tables or keys, values of the wrong type and values out of
// range are refused with ConfigError naming the file, the line and the key.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "data/features.hpp"
#include "data/joint_map.hpp"
#include "nn/network_config.hpp"

namespace gesturecl::train {

struct Config {
  nn::NetworksConfig networks;
  data::FeatureConfig features;
  std::uint64_t seed = 1;
  std::string text;    // the file's text, kept in checkpoints
  std::string source;  // the file name, or "<defaults>"
};

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads and checks a config file.
Config load_config(const std::string& path);
// The same from text; source names it in errors.
Config parse_config(const std::string& text, const std::string& source);
// The built-in defaults (the paper's settings).
Config default_config();

// A joint map file (configs/joint_maps/*.toml): name, root, scale and a [joints] table that maps
// each of the 21 model joints to a name or a list of candidate names. Every model joint must be
// there; unknown keys are refused.
data::JointMap load_joint_map(const std::string& path);

}  // namespace gesturecl::train
