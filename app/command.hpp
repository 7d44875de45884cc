// The `gesturecl` command line: each app/<name>_command.cpp registers its own subcommand with
// its options (add_<name>_command) and returns how to run it; main.cpp only builds the root,
// parses, reports usage errors in one voice and dispatches.
//
// Exit status: 0 success, 1 the work failed (bad input, a device error; one line
// "gesturecl: error: ..."), 2 a usage error (an unknown command or option, a bad value).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "backend/device.hpp"
#include "backend/tuning.hpp"

namespace gesturecl::app {

// Options of the root that every subcommand sees; they work before or after the subcommand.
struct GlobalOptions {
  std::string device;    // --device; empty: $GESTURECL_DEVICE, then the default device
  bool quiet = false;    // --quiet: no progress lines, only results, warnings and errors
  bool verbose = false;  // --verbose: kernel build logs and timings, the kernel cache's place
};

// A registered subcommand. `report` commands (devices, inspect, eval, ...) print their result
// on stdout even under --quiet; the others print progress there, which --quiet silences.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
  bool report = false;
};

Command add_devices_command(CLI::App& cli, const GlobalOptions& global);
Command add_smoke_command(CLI::App& cli, const GlobalOptions& global);
Command add_conformance_command(CLI::App& cli, const GlobalOptions& global);
Command add_bench_command(CLI::App& cli, const GlobalOptions& global);
Command add_synth_command(CLI::App& cli, const GlobalOptions& global);
Command add_prepare_command(CLI::App& cli, const GlobalOptions& global);
Command add_init_command(CLI::App& cli, const GlobalOptions& global);
Command add_train_command(CLI::App& cli, const GlobalOptions& global);
Command add_generate_command(CLI::App& cli, const GlobalOptions& global);
Command add_eval_command(CLI::App& cli, const GlobalOptions& global);
Command add_view_command(CLI::App& cli, const GlobalOptions& global);
Command add_render_command(CLI::App& cli, const GlobalOptions& global);
Command add_inspect_command(CLI::App& cli, const GlobalOptions& global);
Command add_tune_command(CLI::App& cli, const GlobalOptions& global);

// The tuning every command builds its kernels with on `device`: its tuning file, or
// $GESTURECL_TUNING (tune/tuning_file.hpp, find_tuning); with --verbose, a line saying which.
// selected = false for a device used beside the selected one (tune/tuning_file.hpp).
Tuning device_tuning(const DeviceInfo& device, bool selected = true);

// Checks shared by several commands' options.
// A seed: a decimal integer in [0, 2^64); "-1", "", "1.5", "0x10" and values past 2^64 refused.
extern const CLI::Validator kSeed;
std::uint64_t seed_value(const std::string& checked_text);
// An output path must name something: -o '' would write into the current folder.
extern const CLI::Validator kNonEmptyPath;

}  // namespace gesturecl::app
