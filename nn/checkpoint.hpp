// Checkpoints: one safetensors file (io/safetensors.hpp) holding the tensors of any set of
// networks under their PyTorch-style names ("generator.gru.weight_ih_l0",
// "phase_classifier.bilstm.weight_hh_l0_reverse", "generator.bn.running_mean", ...), in F32,
// and string metadata:
//   format          "gesturecl-checkpoint"
//   format_version  "2" (kCheckpointFormatVersion); version 1 files (before the minibatch
//                   discriminator got its second feed-forward layer) still load every network
//                   but the minibatch discriminator, which is refused with that reason
//   networks        the saved networks' names, comma-separated
//   config          the configuration the networks were built from (TOML text)
//   stage, step     the training stage and its step
//   normalisation   the feature normalisation statistics (JSON text; "{}" when none)
//   layer_order     "<network>.<layer>" names in forward order, comma-separated (for inspect)
//   train_state     what a resumed training run needs beyond the tensors (JSON text; "{}" when
//                   none; optional): counters, the history index, the stage's progress
//   provenance      where the networks come from (JSON text; "{}" when unknown; optional):
//                   the build, the device and driver, the dataset (train/provenance.hpp)
// Beside the networks a checkpoint may hold extra tensors (optimizer state, "optim.<...>"),
// saved and loaded by name with the same all-or-nothing checks.
// Saving is atomic (temporary file + rename). Loading checks everything before it changes
// anything: the format and its version, and, for every requested network, that each of its
// tensors is present with its shape and that the file holds no other tensor under its name.
// Any problem throws CheckpointError naming the file and the problem, and no network is
// touched. Networks of the file that were not requested are ignored (a generator can be loaded
// from a full training checkpoint).
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "nn/networks/network.hpp"
#include "io/safetensors.hpp"

namespace gesturecl::nn {

constexpr int kCheckpointFormatVersion = 2;
constexpr int kOldestCheckpointFormatVersion = 1;

struct CheckpointInfo {
  int format_version = kCheckpointFormatVersion;  // filled by load/read; save writes the current
  std::string config;             // TOML text
  std::string stage;              // e.g. "pretrain_generator"
  long step = 0;
  std::string normalisation = "{}";  // JSON text
  std::string train_state = "{}";    // JSON text
  std::string provenance = "{}";     // JSON text
  std::vector<std::string> networks;     // filled by load/read; ignored by save
  std::vector<std::string> layer_order;  // likewise
};

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void save_checkpoint(const std::string& path, const std::vector<Network*>& networks,
                     const CheckpointInfo& info, const std::vector<StateTensor>& extra = {});
// Loads the listed networks and extra tensors (all or nothing) and returns the metadata.
CheckpointInfo load_checkpoint(const std::string& path, const std::vector<Network*>& networks,
                               const std::vector<StateTensor>& extra = {});
// The metadata alone (checks the format and version).
CheckpointInfo read_checkpoint_info(const std::string& path);
// The metadata of a file already read (path names it in errors).
CheckpointInfo checkpoint_info(const io::TensorFile& file, const std::string& path);

}  // namespace gesturecl::nn
