// The prepared dataset on disk, what `gesturecl prepare` writes and training reads:
//   CACHE/takes/NAME.safetensors   per take, F32: speech (frames, 27), motion (frames, 63),
//                                  phase6 and phase4 (frames; -1 unannotated), at 100 fps;
//                                  metadata: the source files, fps, frames
//   CACHE/dataset.json             the takes, the skipped ones with why, the validation segments
//                                  (take, start and end frame at 100 fps), the normalisation
//                                  (from the training frames only), the config text, the
//                                  motion's unit (cm) and the joint map that gave it
// The folder is written as a unit (io::StagingDir): a kill or a full disk during prepare leaves
// the previous cache or none, never a mix. read_cache checks the index against the takes
// (validation segments inside their takes, a finite normalisation of the right size).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "data/windows.hpp"

namespace gesturecl::data {

// Version 2: speech rows centred on t * 10 ms, motion in centimetres, the joint map recorded.
constexpr int kDatasetFormatVersion = 2;

struct DatasetCache {
  std::vector<data::PreparedTake> takes;
  std::vector<std::string> skipped;  // "NAME: why"
  std::vector<data::Segment> validation;
  data::Normalisation normalisation;
  std::string config;
  config::JointMap joint_map;  // name, source, scale and hold_frames (its candidates are not kept)
};

// A name with the bytes that are not valid UTF-8 replaced by '_' (take names in the cache).
std::string utf8_name(const std::string& name);

// The normalisation as JSON text (also what checkpoints keep in their metadata), and back
// (throws naming `source` when the text is not one).
std::string normalisation_json(const data::Normalisation& z);
data::Normalisation parse_normalisation(const std::string& text, const std::string& source);
// 27 speech and 63 motion means and deviations, all finite, the deviations positive; throws
// DataError naming `source` and the first value that is not.
void check_normalisation(const data::Normalisation& n, const std::string& source);

void write_take(const std::string& path, const data::PreparedTake& take, const data::Take& source);
data::PreparedTake read_take(const std::string& path);
void write_cache(const std::string& dir, const DatasetCache& cache);
DatasetCache read_cache(const std::string& dir);

// Prepares every take of data_dir into cache_dir. A take that fails is skipped and reported
// (report receives one line per take, as it goes); the others are kept. Throws when no take
// could be prepared.
DatasetCache prepare_dataset(const std::string& data_dir, const std::string& cache_dir, const config::Config& config,
                             const config::JointMap& map, const std::function<void(const std::string&)>& report);

}  // namespace gesturecl::data
