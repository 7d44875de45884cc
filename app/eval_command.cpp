// `gesturecl eval RUN_DIR [--data CACHE] [--split validation|all] [--json OUT]`: a finished run
// measured on held-out data (eval/evaluate.hpp): the tables on stdout, the report as JSON.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "app/command.hpp"
#include "io/resources.hpp"
#include "io/atomic_file.hpp"
#include "eval/evaluate.hpp"

namespace gesturecl::app {

namespace {

namespace fs = std::filesystem;

struct EvalArgs {
  std::string run_dir, cache, split = "validation", json, plots;
};

int run_eval(const GlobalOptions& global, const EvalArgs& args) {
  if (args.split != "validation" && args.split != "all")
    throw std::runtime_error("--split must be validation or all, got '" + args.split + "'");
  const DeviceInfo device = select_device_from_env(global.device);
  Context ctx(device, device_tuning(device));
  eval::EvalOptions o;
  o.cache = args.cache;
  o.all = args.split == "all";
  std::string text;
  const nlohmann::json report = eval::evaluate_run(ctx, args.run_dir, o, text);
  std::cout << text;
  std::string json_path = args.json;
  if (json_path.empty() && !args.plots.empty()) json_path = (fs::path(args.plots) / "eval.json").string();
  if (!args.plots.empty()) fs::create_directories(args.plots);
  if (!json_path.empty()) {
    io::write_file_atomic(json_path, report.dump(2) + "\n");
    std::cout << "eval: the report -> " << json_path << "\n";
  }
  if (!args.plots.empty()) {
    const std::string script = io::resource_dir("scripts") + "/plots.py";
    const auto run = [&](const std::string& what, const std::string& input, const std::string& png) {
      const std::string out = (fs::path(args.plots) / png).string();
      const std::string cmd = "/usr/bin/python3 '" + script + "' " + what + " '" + input + "' '" + out + "'";
      if (std::system(cmd.c_str()) != 0) {
        throw std::runtime_error(out + ": drawing failed (" + cmd + "); the plots need Debian's python3-matplotlib");
      }
    };
    run("curves", args.run_dir, "training_curves.png");
    run("histograms", json_path, "velocity_histograms.png");
  }
  return 0;
}

}  // namespace

Command add_eval_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand(
      "eval", "Measure a finished run on held-out data: classifier F1 (Table 2), discriminator accuracies, generated vs "
              "real motion on windows and on whole held-out sequences through generate's path at 100 and 20 fps "
              "(spread, speed and acceleration histograms, jerk, eq. 4 and 5, GENEA measures, beats, phases)");
  auto args = std::make_shared<EvalArgs>();
  sub->add_option("run_dir", args->run_dir, "a run folder of gesturecl train")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--data", args->cache, "the prepared dataset (default: the one the run was trained on)")
      ->check(CLI::ExistingDirectory);
  sub->add_option("--split", args->split, "validation (default: the held-out segments) or all")
      ->check(CLI::IsMember({"validation", "all"}));
  sub->add_option("--json", args->json, "also write the report as JSON here")->check(kNonEmptyPath);
  sub->add_option("--plots", args->plots, "also draw the training curves and the velocity histograms as PNGs into this "
                                          "folder (matplotlib, scripts/plots.py)")->check(kNonEmptyPath);
  return {sub, [&global, args] { return run_eval(global, *args); }, true};
}

}  // namespace gesturecl::app
