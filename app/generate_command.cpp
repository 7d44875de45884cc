// `gesturecl generate MODEL SPEECH -o OUT [--format F] [--fps 100|20] [--allow-narrowband]`:
// a trained model's motion for a speech recording (eval/generate.hpp), written in one of the
// formats of data/motion_export.hpp, with the speech length, the frames and the real-time factor.
#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>

#include "app/command.hpp"
#include "config/model_skeleton.hpp"
#include "data/motion_export.hpp"
#include "eval/generate.hpp"

namespace gesturecl::app {

namespace {

struct GenerateArgs {
  std::string model, speech, output, format;
  int fps = 100;
  bool allow_narrowband = false;
};

int run_generate(const GlobalOptions& global, const GenerateArgs& args) {
  const data::MotionFormat format = data::motion_format(args.format, args.output);
  const DeviceInfo device = select_device_from_env(global.device);
  Context ctx(device, device_tuning(device));
  const auto t0 = std::chrono::steady_clock::now();
  eval::Model model = eval::load_model(ctx, args.model);
  eval::GenerateOptions o;
  o.fps = args.fps;
  o.allow_narrowband = args.allow_narrowband;
  const eval::Generated g = eval::generate_motion(ctx, model, args.speech, o);
  for (const std::string& w : g.warnings) std::cerr << "gesturecl: warning: " << w << "\n";
  std::vector<std::string> names(config::model_joint_names().begin(), config::model_joint_names().end());
  data::MotionMeta meta;
  meta.parents = config::model_joint_parents();
  meta.bone_lengths = model.bone_lengths;  // the training skeleton's, when the model records them
  data::write_motion(args.output, format, names, g.positions, g.frames, g.fps, meta);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << std::fixed << std::setprecision(2) << "generate: " << args.speech << ": " << g.speech_seconds
            << " s of speech -> " << g.frames << " frames at " << int(g.fps) << " fps ("
            << data::motion_format_name(format) << ", cm) -> " << args.output << " in " << secs
            << " s on " << ctx.device().device_name << ", real-time factor " << std::setprecision(4)
            << secs / g.speech_seconds << "\n";
  return 0;
}

}  // namespace

Command add_generate_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand("generate", "Generate gesture motion for a speech recording with a trained model: "
                                                 "the 21 joints in cm at 100 or 20 fps as BVH, CSV, JSON or NPY");
  auto args = std::make_shared<GenerateArgs>();
  sub->add_option("model", args->model, "a run's model.safetensors, or the run folder")->required()->check(CLI::ExistingPath);
  sub->add_option("speech", args->speech, "speech: WAV or FLAC, any rate and channel count, any length")
      ->required()->check(CLI::ExistingFile);
  sub->add_option("-o,--output", args->output, "motion file to write")->required()->check(kNonEmptyPath);
  sub->add_option("--format", args->format, "bvh (joint rotations on a skeleton), points-bvh (the joints as points), csv, "
                                            "json, npy or genea-npy (a plain (frames, 63) array) (default: by the "
                                            "output's extension)")
      ->check(CLI::IsMember({"bvh", "points-bvh", "csv", "json", "npy", "genea-npy"}));
  sub->add_option("--fps", args->fps, "100 (the one 20 fps motion through a Catmull-Rom spline, passing through its "
                                      "frames) or 20 (default 100)")
      ->check(CLI::IsMember({100, 20}));
  sub->add_flag("--allow-narrowband", args->allow_narrowband,
                "accept speech recorded below 16 kHz (its top mel filters are empty; warned)");
  return {sub, [&global, args] { return run_generate(global, *args); }, false};
}

}  // namespace gesturecl::app
