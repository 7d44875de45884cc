// Where a model comes from, recorded in every checkpoint's `provenance` metadata (JSON text) and
// shown by `gesturecl inspect`: the gesturecl version and the git commit it was built from
// ("-dirty" when tracked files differed), the OpenCL device, platform and driver it trained on,
// the dataset (its folder, an FNV-1a 64-bit hash of its dataset.json, its takes and seconds),
// the ranks, and the training skeleton (`skeleton.bone_lengths_cm`: per model joint the median
// length over the dataset's frames of the bone from its parent, which `generate`'s rotation BVH
// takes as its rest lengths). The final model adds the steps each stage ran. No time stamp: the same run
// (config, data, device, build) writes the same bytes, which the resume test compares.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "backend/device.hpp"
#include "data/dataset_cache.hpp"

namespace gesturecl::train {

// The version and commit of this build.
std::string build_version();
std::string build_commit();

// FNV-1a, 64 bits, as 16 hex digits: a name for a file's bytes (not a cryptographic hash).
std::string fnv1a64_hex(const std::string& bytes);

// The training skeleton's bone lengths (see above), every 5th frame of every take.
std::vector<double> rest_bone_lengths(const data::DatasetCache& cache);

nlohmann::json training_provenance(const DeviceInfo& device, const std::string& cache_dir, const data::DatasetCache& cache,
                                   int ranks);

}  // namespace gesturecl::train
