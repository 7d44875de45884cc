// `gesturecl init -o CHECKPOINT [--config FILE] [--seed N] [--dataset CACHE]`: builds the six
// networks of a configuration on the device, initialises them as Keras does from the seed, and
// saves them as a checkpoint of stage "init" (what training starts from; also what `inspect`
// and scripts/gesturecl_torch.py can open without any training). With a prepared dataset, its
// normalisation statistics go into the checkpoint's metadata.
#include <iostream>

#include "app/commands.hpp"
#include "backend/context.hpp"
#include "nn/formats/checkpoint.hpp"
#include "nn/networks/networks.hpp"
#include "train/config.hpp"
#include "train/dataset_cache.hpp"

namespace gesturecl::app {

int run_init(const GlobalOptions& global, const std::string& output, const std::string& config_path,
             std::optional<std::uint64_t> seed, const std::string& dataset) {
  train::Config config = config_path.empty() ? train::default_config() : train::load_config(config_path);
  if (seed) config.seed = *seed;
  Context ctx(select_device_from_env(global.device));
  nn::Networks nets(ctx, config.networks);
  nets.init(config.seed);
  nn::CheckpointInfo info;
  info.config = config.text.empty() ? "# the built-in defaults (configs/paper.toml)\n" : config.text;
  info.stage = "init";
  info.step = 0;
  if (!dataset.empty()) info.normalisation = train::normalisation_json(train::read_cache(dataset).normalisation);
  nn::save_checkpoint(output, nets.all(), info);
  std::size_t params = 0;
  for (nn::Network* n : nets.all()) params += n->parameter_count();
  std::cout << "init: " << nets.all().size() << " networks, " << params << " parameters, seed "
            << config.seed << " (" << config.source << ") -> " << output << "\n";
  return 0;
}

}  // namespace gesturecl::app
