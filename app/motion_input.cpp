#include "app/motion_input.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "data/joint_map.hpp"
#include "config/model_skeleton.hpp"
#include "data/motion.hpp"
#include "data/motion_export.hpp"
#include "config/config.hpp"

namespace gesturecl::app {

namespace fs = std::filesystem;

namespace {

// A CSV, JSON, JSON lines or NPY file of joint positions (what `generate` writes): its 21 model joints by
// name, in the model's order.
std::vector<float> positions_motion(const std::string& path, data::MotionFormat format, double& fps, int& frames) {
  const data::MotionFile m = data::read_motion(path, format);
  std::vector<int> column;
  for (const char* n : config::model_joint_names()) {
    const auto it = std::find(m.joints.begin(), m.joints.end(), n);
    if (it == m.joints.end()) {
      throw data::DataError(path + ": has no joint '" + n + "' (a positions file needs the 21 model joints by name, as "
                            "gesturecl generate writes them)");
    }
    column.push_back(int(it - m.joints.begin()));
  }
  std::vector<float> out(size_t(m.frames) * 63);
  const size_t J = m.joints.size();
  for (int f = 0; f < m.frames; ++f)
    for (int j = 0; j < config::kModelJoints; ++j)
      for (int c = 0; c < 3; ++c) out[(size_t(f) * 21 + size_t(j)) * 3 + size_t(c)] = m.positions[(size_t(f) * J + size_t(column[size_t(j)])) * 3 + size_t(c)];
  fps = m.fps;
  frames = m.frames;
  return out;
}

}  // namespace

std::vector<float> model_motion(const std::string& path, const std::string& map_name, double& fps, int& frames) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".csv") return positions_motion(path, data::MotionFormat::Csv, fps, frames);
  if (ext == ".json") return positions_motion(path, data::MotionFormat::Json, fps, frames);
  if (ext == ".jsonl") return positions_motion(path, data::MotionFormat::JsonLines, fps, frames);
  if (ext == ".npy") return positions_motion(path, data::MotionFormat::Npy, fps, frames);
  data::MotionClip clip = data::import_motion(path);
  bool model_named = true;
  for (const char* n : config::model_joint_names()) model_named = model_named && clip.skeleton.find(n) >= 0;
  config::JointMap map;
  if (model_named) {
    map.name = "model joints";
    map.source = "(the file's own names)";
    for (int m = 0; m < config::kModelJoints; ++m) map.joints[size_t(m)] = {config::model_joint_names()[size_t(m)]};
  } else {
    const config::Config config = config::default_config();
    map = config::load_joint_map(config::joint_map_path(config, map_name.empty() ? config.data.joint_map : map_name));
    data::ImportOptions io;
    io.lock_root = true;
    io.root = map.root;
    clip = data::import_motion(path, io);
    data::hold_leading_frames(clip, map.hold_frames, path);
  }
  fps = clip.fps;
  frames = clip.frames;
  return data::apply_joint_map(clip, map, path);
}


}  // namespace gesturecl::app
