// `gesturecl render MOTION [MORE ...] [--audio SPEECH] [--fps N] [--joint-map MAP] -o OUT.mp4`:
// the motions drawn side by side as the model's skeleton (front view), with the speech, as an
// MP4 video (H.264 + AAC). The motions are read as `view` reads them (app/motion_input.hpp) and
// sampled at the video's rate (default: the lowest rate among them; --fps a lower one), linearly
// between frames; a shorter motion holds its last pose. The frames are drawn by
// scripts/render.py (matplotlib) and encoded by Debian's ffmpeg, into OUT.partial-PID.mp4,
// renamed to OUT when complete (nothing is left on failure).
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/command.hpp"
#include "io/resources.hpp"
#include "app/motion_input.hpp"
#include "io/atomic_file.hpp"
#include "data/audio.hpp"
#include "config/model_skeleton.hpp"

extern char** environ;

namespace gesturecl::app {

namespace fs = std::filesystem;

namespace {

// Runs argv without a shell; its exit status (or -1 when it could not start).
int run_program(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  for (size_t i = 0; i <= dirs.size(); ++i) {
    if (i == dirs.size() || dirs[i] == ':') {
      const fs::path p = fs::path(dirs.substr(start, i - start)) / program;
      if (::access(p.c_str(), X_OK) == 0) return true;
      start = i + 1;
    }
  }
  return false;
}

// A number as a person writes it: 120, 25, 12.5.
std::string num(double v) {
  std::ostringstream o;
  o << std::setprecision(5) << v;
  return o.str();
}

// Removes a file when it goes out of scope.
struct Scratch {
  std::string path;
  ~Scratch() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

struct RenderArgs {
  std::vector<std::string> motions;
  std::string audio, joint_map, output;
  double fps = 0;     // 0: the motions' lowest rate
  double probe = -1;  // the test hook: a time whose joints' pixel positions are written (< 0: none)
};

int run_render(const RenderArgs& args, bool quiet) {
  if (args.output.empty()) throw std::runtime_error("-o: the video file is empty ('')");
  if (!on_path("ffmpeg")) throw std::runtime_error("ffmpeg is missing (Debian's ffmpeg; scripts/install-deps.sh installs it)");
  const std::string script = io::resource_dir("scripts") + "/render.py";
  if (!fs::exists(script)) throw std::runtime_error(script + ": the drawing script is missing");
  if (args.fps < 0 || args.fps > 240) throw std::runtime_error("--fps " + num(args.fps) + ": 1 to 240 frames a second");
  if (args.motions.size() > 6) throw std::runtime_error("at most 6 motions side by side, got " + std::to_string(args.motions.size()));

  struct Motion {
    std::vector<float> p;
    double fps = 0;
    int frames = 0;
  };
  std::vector<Motion> motions;
  double seconds = 0, lowest = 1e9;
  for (const std::string& path : args.motions) {
    Motion m;
    m.p = model_motion(path, args.joint_map, m.fps, m.frames);
    std::cout << "render: " << path << ": " << m.frames << " frames at " << m.fps << " fps\n";
    seconds = std::max(seconds, m.frames / m.fps);
    lowest = std::min(lowest, m.fps);
    motions.push_back(std::move(m));
  }
  if (!args.audio.empty()) data::read_audio(args.audio);  // a clear error before any drawing
  const double fps = args.fps > 0 ? args.fps : lowest;
  if (args.fps > lowest + 1e-6) {
    throw std::runtime_error("--fps " + num(args.fps) + " is above the motions' lowest rate (" + num(lowest) +
                             " fps): a video shows no more frames than its motion has");
  }
  const int frames = std::max(1, int(std::floor(seconds * fps + 1e-6)));

  // (frames, motions, 21, 3): each motion sampled at k / fps, linearly between its frames.
  const std::string stem = args.output + ".partial-" + std::to_string(::getpid());
  Scratch raw{stem + ".f32"}, spec{stem + ".json"}, partial{stem + ".mp4"};
  {
    std::vector<float> out(size_t(frames) * motions.size() * 63);
    for (int k = 0; k < frames; ++k)
      for (size_t i = 0; i < motions.size(); ++i) {
        const Motion& m = motions[i];
        const double x = std::min(k / fps * m.fps, double(m.frames - 1));
        const int a = int(std::floor(x)), b = std::min(a + 1, m.frames - 1);
        const float w = float(x - a);
        for (int c = 0; c < 63; ++c)
          out[(size_t(k) * motions.size() + i) * 63 + size_t(c)] =
              (1 - w) * m.p[size_t(a) * 63 + size_t(c)] + w * m.p[size_t(b) * 63 + size_t(c)];
      }
    std::ofstream f(raw.path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(out.data()), std::streamsize(out.size() * sizeof(float)));
    if (!f) throw std::runtime_error(raw.path + ": cannot write the frames (disk full?)");
  }
  nlohmann::json s = {{"frames", frames}, {"fps", fps}, {"width", 1280}, {"height", 720}, {"raw", raw.path},
                      {"output", partial.path}, {"audio", args.audio.empty() ? nlohmann::json() : nlohmann::json(args.audio)},
                      {"probe", args.probe < 0 ? nlohmann::json() : nlohmann::json(args.probe)},
                      {"probe_out", args.output + ".probe.json"}, {"quiet", quiet}};
  for (const std::string& m : args.motions) s["names"].push_back(fs::path(m).filename().string());
  const std::vector<int> parents = config::model_joint_parents();
  for (int j = 0; j < config::kModelJoints; ++j) s["bones"].push_back({parents[size_t(j)], j});
  io::write_file_atomic(spec.path, s.dump());
  std::cout << "render: " << frames << " frames at " << fps << " fps (" << frames / fps << " s), 1280x720"
            << (args.audio.empty() ? "" : ", with " + args.audio) << "\n";
  std::cout.flush();
  const int rc = run_program({"/usr/bin/python3", script, spec.path});
  if (rc != 0) {
    throw std::runtime_error(args.output + ": rendering failed (" + script + " exited " + std::to_string(rc) +
                             "; it needs Debian's python3-matplotlib and ffmpeg)");
  }
  fs::rename(partial.path, args.output);
  std::cout << "render: " << args.output << "\n";
  return 0;
}

}  // namespace

Command add_render_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand("render", "Draw motions side by side as skeletons (front view, matplotlib) into an "
                                               "MP4 video (H.264) with the speech (AAC), encoded by ffmpeg, with a "
                                               "progress line");
  auto args = std::make_shared<RenderArgs>();
  sub->add_option("motions", args->motions, "motion files, as view reads them (BVH, FBX; CSV, JSON, JSON lines, NPY as generate "
                                            "writes them)")->required()->check(CLI::ExistingFile);
  sub->add_option("--audio", args->audio, "the speech to put in the video (WAV, FLAC)")->check(CLI::ExistingFile);
  sub->add_option("--fps", args->fps, "frames a second of the video (default: the motions' lowest rate; at most that)");
  sub->add_option("--joint-map", args->joint_map, "joint map for files without the model's joint names (default: the "
                                                  "config's [data] joint_map)");
  sub->add_option("--probe", args->probe, "test hook: write OUT.probe.json with every joint's pixel position in the "
                                          "frame at this time (seconds)");
  sub->add_option("-o,--output", args->output, "the MP4 video to write")->required()->check(kNonEmptyPath);
  return {sub, [&global, args] { return run_render(*args, global.quiet); }, false};
}

}  // namespace gesturecl::app
