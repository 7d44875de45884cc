// The TOML configuration (configs/paper.toml is the reference file; toml++ parses it). A file
// states only what it changes: every key has a built-in default, the paper's
// (config/networks.hpp). Unknown tables or keys, values of the wrong type and values out of
// range are refused with ConfigError naming the file, the line and the key.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/features.hpp"
#include "config/joint_map.hpp"
#include "config/model_skeleton.hpp"
#include "config/networks.hpp"

namespace gesturecl::config {

// [data]: how `gesturecl prepare` reads a dataset folder.
struct DataConfig {
  std::string joint_map = "synthetic";  // a name (configs/joint_maps/NAME.toml) or a .toml path
  float length_tolerance = 0.5f;        // seconds audio and motion may differ
  int validation_segments = 13;         // §4.2: 13 random 30 s segments without overlap
  float validation_seconds = 30.0f;
  std::string annotation_tier;          // ELAN tier / ANVIL track; empty: auto
  bool allow_narrowband = false;        // accept audio recorded below 2 x [features] mel_high (warned)
};

// [skeleton]: which of the 21 model joints feed the phase classifier and the displacement
// discriminator, and the (fingertip, wrist) pairs of the finger penalty (eq. 5), by name.
struct SkeletonConfig {
  std::vector<int> arm_joints = config::arm_joints();     // model joint indices
  std::vector<int> finger_pairs = config::finger_wrist_pairs();  // (tip, wrist) flattened
};

// [train] and its sub-tables: every number of the schedule (train/schedule.hpp). The paper gives
// the schedule's structure (§4.2, §5.2, §6.1, §6.2, §7) and a few numbers (the 70 % accuracy
// over 3 batches, the 2:4:4:1 weights, one objective step per two adversarial steps, RMSprop in
// adversarial training); the rest is ours, marked "not in the paper" in configs/paper.toml.
struct ClassifierTrainConfig {     // [train.classifier], §4.2
  int steps = 3000;
  float learning_rate = 1e-3f;     // Adam
  std::string class_weights = "none";  // "none" or "balanced" (inverse frequency in training)
  int validate_every = 250;        // steps between validation F1 (model selection)
};
struct PretrainConfig {            // [train.pretrain], §5.2
  int steps = 4000;
  float learning_rate = 1e-3f;     // Adam
  int history_every = 250;         // a generator snapshot every N steps: h0 .. hK
  float velocity_weight = 10.0f;   // + weight * MSE of the frame offsets; not in the paper
};
struct PhasePretrainConfig {       // [train.phase_pretrain], §6.1
  float learning_rate = 1e-4f;     // RMSprop
  float accuracy = 0.7f;           // the paper's 70 %
  int streak = 3;                  // the paper's three batches in a row
  int max_steps = 4000;            // the stage ends with a warning when it gets here
};
struct MotionPretrainConfig {      // [train.motion_pretrain], §6.2
  int steps = 1000;
  float discriminator_learning_rate = 1e-4f;  // RMSprop
  float generator_learning_rate = 1e-4f;      // RMSprop, the fresh generator
};
struct AdversarialConfig {         // [train.adversarial], §7
  int steps = 4000;
  float generator_learning_rate = 5e-5f;      // RMSprop
  float discriminator_learning_rate = 1e-4f;  // RMSprop
  float weight_phase = 2, weight_motion = 4, weight_minibatch = 4, weight_displacement = 1;  // eq. 3
  int objective_every = 1;         // the paper: one objective step per two adversarial steps (§7.2); 1 measured
  float mse_weight = 1.0f;         // the objective step: MSE (eq. 1) ...
  float continuity_weight = 1.0f;  // ... + continuity (eq. 4) ...
  float finger_weight = 0.01f;     // ... + fingers (eq. 5, on positions in the skeleton's units)
  float velocity_weight = 10.0f;   // ... + the MSE of the frame offsets (not in the paper)
  // A discriminator whose accuracy (the mean of real and generated) on a step's batches was
  // above this is not updated on the next step (1: always updated, the paper's); not in the paper.
  float discriminator_ceiling = 0.8f;
  // Whether the objective step keeps its own RMSprop state (Own) or shares the adversarial
  // generator updates' (Shared, one Keras optimizer for both compiled models); not in the paper.
  enum class ObjectiveOptimizer { Shared, Own };
  ObjectiveOptimizer objective_optimizer = ObjectiveOptimizer::Own;
};
struct TrainConfig {               // [train]
  int batch = 32;                  // B consecutive windows of one take and offset
  int log_every = 50;              // a progress line (and a host read of the losses) every N steps
  int checkpoint_every = 500;      // a resumable checkpoint every N steps of a stage
  ClassifierTrainConfig classifier;
  PretrainConfig pretrain;
  PhasePretrainConfig phase_pretrain;
  MotionPretrainConfig motion_pretrain;
  AdversarialConfig adversarial;
};

struct Config {
  config::NetworksConfig networks;
  // [model] speech_frames and speech_window: the mean of 25 100 fps frames (250 ms) centred on
  // each 20 fps frame; not in the paper.
  config::SpeechFrames speech_frames = {config::SpeechFrames::Mean, 25};
  int warmup_frames = 20;  // [model] warmup_frames: speech before each training window; not in the paper
  TrainConfig train;
  SkeletonConfig skeleton;
  config::FeatureConfig features;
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
config::JointMap load_joint_map(const std::string& path);
// The joint map a config names: a path (relative to the config's folder), or a name looked up
// as joint_maps/NAME.toml beside the config, then in gesturecl's own configs/ (io/resources.hpp: the source tree's, or PREFIX/share/gesturecl's once installed).
std::string joint_map_path(const Config& config, const std::string& name_or_path);

}  // namespace gesturecl::config
