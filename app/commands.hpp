// The subcommands of the `gesturecl` command line, one function per subcommand, each returning
// the process exit code. main.cpp only parses flags and dispatches.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gesturecl::app {

// Options every subcommand sees.
struct GlobalOptions {
  std::string device;  // --device; empty means $GESTURECL_DEVICE, then the default device
};

// `gesturecl devices`: every platform and device, and which one is selected.
int run_devices(const GlobalOptions& global);

// `gesturecl smoke`: runs a tiny kernel on the selected device and checks it against the host.
int run_smoke(const GlobalOptions& global, int count);

// `gesturecl bench`: runs the benchmark binary (bench/gesturecl_bench beside gesturecl), in
// short mode or full, passing further arguments (Google Benchmark flags) through.
int run_bench(const GlobalOptions& global, bool short_mode, const std::vector<std::string>& extra);

// `gesturecl conformance`: every kernel family against the host references on the selected
// device (conformance/conformance.hpp); exit 1 on any mismatch.
struct ConformanceArgs {
  bool quick = false;
  bool no_peer = false;               // skip the PoCL time comparison
  std::string json;                   // write the report here as JSON too
  std::vector<std::string> families;  // only these (empty: all)
};
int run_conformance(const GlobalOptions& global, const ConformanceArgs& args);

// `gesturecl init`: the six networks of a config, initialised from a seed (none: the
// config's), saved as a checkpoint; dataset (a prepared cache, may be empty) gives the
// normalisation statistics.
int run_init(const GlobalOptions& global, const std::string& output, const std::string& config_path,
             std::optional<std::uint64_t> seed, const std::string& dataset);

// `gesturecl prepare`: a dataset folder into a training cache.
int run_prepare(const std::string& data_dir, const std::string& cache_dir, const std::string& config_path,
                const std::string& joint_map);

// `gesturecl synth`: the synthetic speech-gesture corpus.
int run_synth(const std::string& dir, double minutes, std::uint64_t seed, double take_seconds);

// `gesturecl train`: the paper's training schedule over a prepared dataset, into a run folder.
struct TrainArgs {
  std::string cache, run_dir, config;
  std::string stages;   // comma-separated subset of the five stages; empty: all
  std::string without;  // comma-separated discriminators to drop from eq. 3
  bool mse_only = false;
  bool resume = false;
};
int run_train(const GlobalOptions& global, const TrainArgs& args);

// `gesturecl inspect`: a checkpoint's metadata, networks, layers and parameter counts.
// gesturecl generate MODEL SPEECH -o OUT
struct GenerateArgs {
  std::string model, speech, output, format;
  int fps = 100;
  bool allow_narrowband = false;
};
int run_generate(const GlobalOptions& global, const GenerateArgs& args);

// gesturecl eval RUN_DIR
struct EvalArgs {
  std::string run_dir, cache, split = "validation", json, plots;
};
int run_eval(const GlobalOptions& global, const EvalArgs& args);

// gesturecl view MOTION... -o PAGE
struct ViewArgs {
  std::vector<std::string> motions;
  std::string audio, phases, joint_map, output;
};
int run_view(const ViewArgs& args);

struct RenderArgs {
  std::vector<std::string> motions;
  std::string audio, joint_map, output;
  double fps = 0;      // 0: the motions' lowest rate
  double probe = -1;   // the test hook: a time whose joints' pixel positions are written (< 0: none)
};
int run_render(const RenderArgs& args);

int run_inspect(const std::string& path, bool print_config);

}  // namespace gesturecl::app
