// `gesturecl view MOTION [MORE ...] [--audio SPEECH] [--phases FILE] [--joint-map MAP] -o PAGE`:
// one self-contained HTML page (app/viewer.html, three.js from Debian's libjs-three inlined)
// that plays the motions side by side as the model's 21-joint skeleton, in sync with the
// speech, with play/pause, a timeline and the current phase label. A motion file whose
// skeleton has the 21 model joints by name (what `gesturecl generate` writes: BVH, or CSV, JSON
// and NPY positions read by data::read_motion) is shown as it is; any other BVH or FBX is
// mapped like `prepare` maps it (the joint map, the root locked, in cm).
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/command.hpp"
#include "app/motion_input.hpp"
#include "io/atomic_file.hpp"
#include "data/joint_map.hpp"
#include "config/model_skeleton.hpp"
#include "data/motion.hpp"
#include "data/motion_export.hpp"
#include "data/phases.hpp"
#include "config/config.hpp"
#include "viewer_html.hpp"

namespace gesturecl::app {

namespace fs = std::filesystem;

namespace {

std::string read_bytes(const std::string& path) {
  return io::read_small_file(path, "a file to embed in the page (at most 1 GiB)", 1u << 30);
}

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned a = uint8_t(bytes[i]), b = i + 1 < bytes.size() ? uint8_t(bytes[i + 1]) : 0,
                   c = i + 2 < bytes.size() ? uint8_t(bytes[i + 2]) : 0;
    const unsigned v = (a << 16) | (b << 8) | c;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

// The model skeleton's bones as (parent, child) model joints; -1: the locked root at the origin.
std::vector<std::pair<int, int>> model_bones() {
  std::vector<std::pair<int, int>> b;
  const std::vector<int> parents = config::model_joint_parents();
  for (int j = 0; j < config::kModelJoints; ++j) b.push_back({parents[size_t(j)], j});
  return b;
}

void replace(std::string& text, const std::string& placeholder, const std::string& with) {
  const size_t at = text.find(placeholder);
  if (at == std::string::npos) throw std::logic_error("viewer.html lacks " + placeholder);
  text.replace(at, placeholder.size(), with);
}

struct ViewArgs {
  std::vector<std::string> motions;
  std::string audio, phases, joint_map, output;
};

int run_view(const ViewArgs& args) {
  const char* env = std::getenv("GESTURECL_THREE_JS");
  const std::string three_path = env && *env ? env : "/usr/share/javascript/three/three.min.js";
  if (!fs::exists(three_path)) {
    throw std::runtime_error(three_path + ": three.js is missing (Debian's libjs-three; scripts/install-deps.sh installs "
                             "it, or set GESTURECL_THREE_JS)");
  }
  std::ostringstream data;
  data << std::fixed << std::setprecision(2) << "{\"joints\": [";
  for (int m = 0; m < config::kModelJoints; ++m) data << (m ? ", " : "") << "\"" << config::model_joint_names()[size_t(m)] << "\"";
  data << "],\n\"bones\": [";
  const auto bones = model_bones();
  for (size_t k = 0; k < bones.size(); ++k) data << (k ? ", " : "") << "[" << bones[k].first << ", " << bones[k].second << "]";
  data << "],\n\"motions\": [";
  for (size_t i = 0; i < args.motions.size(); ++i) {
    double fps = 0;
    int frames = 0;
    const std::vector<float> p = model_motion(args.motions[i], args.joint_map, fps, frames);
    data << (i ? ",\n" : "") << "{\"name\": \"" << fs::path(args.motions[i]).filename().string() << "\", \"fps\": "
         << std::setprecision(6) << fps << std::setprecision(2) << ", \"frames\": " << frames << ", \"positions\": [";
    for (size_t k = 0; k < p.size(); ++k) data << (k ? "," : "") << p[k];
    data << "]}";
    std::cout << "view: " << args.motions[i] << ": " << frames << " frames at " << fps << " fps\n";
  }
  data << "],\n\"audio\": ";
  if (!args.audio.empty()) {
    const data::Audio a = data::read_audio(args.audio);  // checks that it is audio, and its length
    const std::string ext = fs::path(args.audio).extension().string();
    data << "{\"seconds\": " << a.seconds() << ", \"uri\": \"data:audio/" << (ext == ".flac" ? "flac" : "wav")
         << ";base64," << base64(read_bytes(args.audio)) << "\"}";
  } else {
    data << "null";
  }
  data << ",\n\"phases\": ";
  if (!args.phases.empty()) {
    data << "[";
    const auto segments = data::read_phases(args.phases);
    for (size_t k = 0; k < segments.size(); ++k)
      data << (k ? ", " : "") << "{\"start\": " << std::setprecision(4) << segments[k].start << ", \"end\": "
           << segments[k].end << ", \"label\": \"" << data::phase_name(segments[k].phase) << "\"}";
    data << "]";
  } else {
    data << "null";
  }
  data << "}";
  std::string page = kViewerHtml;
  replace(page, "/*THREE_JS*/", read_bytes(three_path));
  replace(page, "/*GESTURECL_DATA*/", data.str());
  io::write_file_atomic(args.output, page);
  std::cout << "view: " << args.motions.size() << " motion(s)" << (args.audio.empty() ? "" : " with audio") << " -> "
            << args.output << " (" << page.size() / 1024 << " KiB; open it in a browser)\n";
  return 0;
}

}  // namespace

Command add_view_command(CLI::App& cli, const GlobalOptions&) {
  CLI::App* sub = cli.add_subcommand(
      "view", "Write one self-contained HTML page that plays motions side by side as 3D skeletons (three.js, inlined), "
              "in sync with the speech, with play/pause, a timeline and the current phase label");
  auto args = std::make_shared<ViewArgs>();
  sub->add_option("motions", args->motions, "motion files (BVH, FBX; CSV, JSON, JSON lines, NPY as generate writes them): generated "
                                            "ones as they are, others through the joint map")
      ->required()->check(CLI::ExistingFile);
  sub->add_option("--audio", args->audio, "the speech to play with them (WAV, FLAC)")->check(CLI::ExistingFile);
  sub->add_option("--phases", args->phases, "phase annotation (TSV, ELAN .eaf, ANVIL) whose label is shown")
      ->check(CLI::ExistingFile);
  sub->add_option("--joint-map", args->joint_map, "joint map for files without the model's joint names (default: the "
                                                  "config's [data] joint_map)");
  sub->add_option("-o,--output", args->output, "the HTML page to write")->required()->check(kNonEmptyPath);
  return {sub, [args] { return run_view(*args); }, false};
}

}  // namespace gesturecl::app
