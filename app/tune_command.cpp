// `gesturecl tune`: measure the kernels' parameters on the selected device and write the
// fastest to its tuning file (tune/tuner.hpp, tune/tuning_file.hpp), which every command then
// uses on that device.
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/command.hpp"
#include "backend/device.hpp"
#include "tune/tuner.hpp"
#include "tune/tuning_file.hpp"

namespace gesturecl::app {

namespace {

struct TuneArgs {
  bool quick = false;
  std::vector<std::string> groups;
  std::string output;  // empty: the device's file in the tuning folder
};

int run_tune(const GlobalOptions& global, const TuneArgs& args) {
  const DeviceInfo device = select_device_from_env(global.device);
  const tune::DeviceKey key = tune::DeviceKey::of(device);
  const std::filesystem::path path = args.output.empty() ? tune::default_tuning_path(key) : std::filesystem::path(args.output);
  // The groups not measured now keep what the file already holds for this device.
  tune::TuningFile file;
  file.key = key;
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    tune::TuningFile old = tune::read_tuning_file(path);
    if (old.key != key) {
      throw std::runtime_error(path.string() + " was tuned on " + old.key.label() + ", not on the selected " +
                               key.label() + ": give another -o, or remove it");
    }
    file.tuning = old.tuning;
    file.tuned_json = old.tuned_json;
  }
  if (!global.quiet) {
    std::cerr << "tune: " << device.label() << (args.quick ? ", quick" : ", full") << " -> " << path.string() << "\n";
  }
  tune::TuneOptions options;
  options.quick = args.quick;
  options.groups = args.groups;
  options.progress = global.quiet ? nullptr : &std::cerr;
  const tune::TuneReport report = tune::run_tuner(device, options);
  std::cout << tune::format_report(report);
  // The measured groups' values replace all the file held for them (a SIMT shape's sizes do not
  // outlive a CPU-shape winner); the other groups' stay.
  Tuning merged;
  for (const auto& [name, value] : file.tuning.values()) {
    bool measured = false;
    for (const tune::GroupResult& g : report.groups) measured = measured || name.rfind(g.group + ".", 0) == 0;
    if (!measured) merged.set(name, value);
  }
  const Tuning best = report.best();
  for (const auto& [name, value] : best.values()) merged.set(name, value);
  file.tuning = merged;
  file.tuned_json = tune::report_json(report, file.tuned_json);
  tune::write_tuning_file(path, file);
  std::cout << "tune: wrote " << path.string() << " (" << file.tuning.describe() << ")\n";
  if (args.output.empty()) {
    std::cout << "tune: every command on this device now uses it (gesturecl devices shows it; GESTURECL_TUNING=off "
                 "ignores it)\n";
  } else {
    std::cout << "tune: GESTURECL_TUNING=" << path.string()
              << " makes the commands use it, or copy it into " << tune::tuning_dir().string() << "/\n";
  }
  return 0;
}

}  // namespace

Command add_tune_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand(
      "tune", "Measure the kernels' shapes and tile sizes on the selected device, each checked against the references, "
              "and write the fastest to the device's tuning file, which every command then uses");
  auto args = std::make_shared<TuneArgs>();
  sub->add_flag("--quick", args->quick, "fewer candidates and runs (about a minute on PoCL, 2 cores)");
  sub->add_option("--family", args->groups, "only these groups (gemm, lstm, gru, batchnorm); repeatable; default all")
      ->check(CLI::IsMember({"gemm", "lstm", "gru", "batchnorm"}));
  sub->add_option("-o,--output", args->output,
                  "write the tuning file here instead of the device's file in the tuning folder "
                  "($GESTURECL_CACHE_DIR/tuning, else ~/.cache/gesturecl/tuning)")
      ->check(kNonEmptyPath);
  return {sub, [&global, args] { return run_tune(global, *args); }, true};
}

}  // namespace gesturecl::app
