// Datasets: a folder of takes, each NAME.wav (or .flac) + NAME.bvh (or .fbx) + an optional
// phase annotation NAME.tsv / .eaf / .anvil. prepare_take() extracts everything once, at 100 fps:
// the 27 speech features (data/features.hpp), the 63 model joint values (data/motion.hpp, the
// root locked, resampled to 100 fps, data/joint_map.hpp) and the per-frame phase classes in both
// schemes (data/phases.hpp). Audio and motion must agree in length within `length_tolerance`
// seconds; both are then cut to the shorter. Training reads these through data/dataset_cache
// and data/windows.hpp (20 fps from 5 offsets, 5 s windows).
#pragma once

#include <string>
#include <vector>

#include "data/features.hpp"
#include "data/joint_map.hpp"
#include "data/phases.hpp"

namespace gesturecl::data {

struct Take {
  std::string name;
  std::string audio, motion, annotation;  // paths; annotation may be empty
};

// Takes found in `dir`, by name (the file's name without its extension), in either layout:
//   - side by side: dir/NAME.wav (or .flac), dir/NAME.bvh (or .fbx), optionally dir/NAME.tsv,
//     .eaf or .anvil (phase annotations);
//   - sibling folders, as the GENEA challenges ship them: dir/Audio/ or dir/wav/ for the speech,
//     dir/Motion/ or dir/bvh/ for the motion, optionally dir/Phases/ or dir/annotations/ for
//     phase annotations (folder names in any case; GENEA 2022-23's tsv/ holds transcripts, not
//     phases, and is not read).
// Both may be mixed; a name found twice for one role is refused naming both files. Files that do
// not pair up are listed in `unpaired` with why. `layout`, when given, receives a line saying
// which folders were read.
std::vector<Take> find_takes(const std::string& dir, std::vector<std::string>* unpaired = nullptr,
                             std::string* layout = nullptr);

struct PrepareOptions {
  config::FeatureConfig features;
  config::JointMap joint_map;
  double length_tolerance = 0.5;  // seconds
  std::string annotation_tier;    // ELAN tier / ANVIL track; empty: auto
  bool allow_narrowband = false;  // accept audio whose band ends below mel_high (with a warning)
};

struct PreparedTake {
  std::string name;
  int frames = 0;                 // at 100 fps
  std::vector<float> speech;      // (frames, 27): 26 MFCC, F0
  std::vector<float> motion;      // (frames, 63)
  std::vector<int> phase6, phase4;  // (frames), kUnannotated without annotation
  double audio_seconds = 0, motion_seconds = 0;
  std::vector<std::string> warnings;  // accepted, but worth a line in the report
  int annotated_frames() const;
};

// Throws DataError naming the take's file, the place and the problem. Audio recorded at a rate
// whose band ends below [features] mel_high is refused (its top mel filters would read only the
// log floor) unless allow_narrowband, then warned. The motion, in centimetres after the joint
// map's scale, must put the head 20 to 250 cm from the hips (the median over frames); outside
// that the map's scale is wrong for the file.
std::string narrowband_problem(const std::string& path, int source_rate, const config::FeatureConfig& features);
PreparedTake prepare_take(const Take& take, const PrepareOptions& options);

}  // namespace gesturecl::data
