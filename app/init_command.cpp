// `gesturecl init -o CHECKPOINT [--config FILE] [--seed N] [--dataset CACHE]`: builds the six
// networks of a configuration on the device, initialises them as Keras does from the seed, and
// saves them as a checkpoint of stage "init" (what training starts from; also what `inspect`
// and scripts/gesturecl_torch.py can open without any training). With a prepared dataset, its
// normalisation statistics go into the checkpoint's metadata.
#include <iostream>
#include <memory>
#include <optional>

#include "app/command.hpp"
#include "backend/context.hpp"
#include "nn/checkpoint.hpp"
#include "nn/networks/networks.hpp"
#include "config/config.hpp"
#include "data/dataset_cache.hpp"

namespace gesturecl::app {

namespace {

struct InitArgs {
  std::string output, config, seed, dataset;
};

int run_init(const GlobalOptions& global, const InitArgs& args) {
  const std::string& output = args.output;
  const std::string& config_path = args.config;
  const std::string& dataset = args.dataset;
  const std::optional<std::uint64_t> seed =
      args.seed.empty() ? std::optional<std::uint64_t>() : seed_value(args.seed);
  config::Config config = config_path.empty() ? config::default_config() : config::load_config(config_path);
  if (seed) config.seed = *seed;
  const DeviceInfo device = select_device_from_env(global.device);
  Context ctx(device, device_tuning(device));
  nn::Networks nets(ctx, config.networks);
  nets.init(config.seed);
  nn::CheckpointInfo info;
  info.config = config.text.empty() ? "# the built-in defaults (configs/paper.toml)\n" : config.text;
  info.stage = "init";
  info.step = 0;
  if (!dataset.empty()) info.normalisation = data::normalisation_json(data::read_cache(dataset).normalisation);
  nn::save_checkpoint(output, nets.all(), info);
  std::size_t params = 0;
  for (nn::Network* n : nets.all()) params += n->parameter_count();
  std::cout << "init: " << nets.all().size() << " networks, " << params << " parameters, seed "
            << config.seed << " (" << config.source << ") -> " << output << "\n";
  return 0;
}

}  // namespace

Command add_init_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand("init", "Build the six networks of a config, initialise them as Keras does from a "
                                             "seed, and save them as a checkpoint (stage \"init\")");
  auto args = std::make_shared<InitArgs>();
  sub->add_option("-o,--output", args->output, "checkpoint to write (.safetensors)")->required()->check(kNonEmptyPath);
  sub->add_option("-c,--config", args->config, "TOML config (default: the built-in paper settings, configs/paper.toml)")
      ->check(CLI::ExistingFile);
  sub->add_option("--seed", args->seed, "initialisation seed, an integer in [0, 2^64) (default: the config's [model] seed)")
      ->check(kSeed);
  sub->add_option("--dataset", args->dataset, "a prepared dataset (gesturecl prepare): its normalisation statistics go "
                                              "into the checkpoint")
      ->check(CLI::ExistingDirectory);
  return {sub, [&global, args] { return run_init(global, *args); }, false};
}

}  // namespace gesturecl::app
