// A motion file as the model's 21 joints, for the commands that show motion (view, render): a
// file with the 21 model joints by name (what `gesturecl generate` writes: BVH, or CSV, JSON and
// NPY positions read by data::read_motion) as it is; any other BVH or FBX mapped like `prepare`
// maps it (the joint map, default the config's [data] joint_map; the root locked; in cm).
#pragma once

#include <string>
#include <vector>

namespace gesturecl::app {

// (frames, 63) positions in cm; fps and frames receive the file's rate and length.
std::vector<float> model_motion(const std::string& path, const std::string& map_name, double& fps, int& frames);

}  // namespace gesturecl::app
