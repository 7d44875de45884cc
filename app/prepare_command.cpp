// `gesturecl prepare DATA_DIR -o CACHE [-c CONFIG] [--joint-map MAP]`: extracts the speech
// features, the model joints and the phase labels of every take once (data/dataset_cache.hpp),
// with a line per take; a take that fails is reported and skipped, the others are kept.
#include <iostream>
#include <memory>

#include "app/command.hpp"
#include "io/text.hpp"
#include "data/dataset_cache.hpp"

namespace gesturecl::app {

namespace {

struct PrepareArgs {
  std::string data_dir, cache_dir, config, joint_map;
};

int run_prepare(const PrepareArgs& args) {
  const std::string& data_dir = args.data_dir;
  const std::string& cache_dir = args.cache_dir;
  const std::string& config_path = args.config;
  const std::string& joint_map = args.joint_map;
  const config::Config config = config_path.empty() ? config::default_config() : config::load_config(config_path);
  const std::string map_path = config::joint_map_path(config, joint_map.empty() ? config.data.joint_map : joint_map);
  const config::JointMap map = config::load_joint_map(map_path);
  std::cout << "prepare: " << data_dir << " -> " << cache_dir << " (joint map '" << map.name << "', " << map_path
            << ")" << std::endl;
  const data::DatasetCache c = data::prepare_dataset(
      data_dir, cache_dir, config, map, [](const std::string& line) { std::cout << "  " << line << std::endl; });
  long frames = 0, annotated = 0;
  for (const auto& t : c.takes) {
    frames += t.frames;
    annotated += t.annotated_frames();
  }
  std::cout << "prepare: " << io::count(long(c.takes.size()), "take") << ", " << io::number(frames / 100.0) << " s ("
            << io::number(annotated / 100.0) << " s annotated), " << c.skipped.size() << " skipped, "
            << io::count(long(c.validation.size()), "validation segment") << " -> " << cache_dir << "/dataset.json" << std::endl;
  return 0;
}

}  // namespace

Command add_prepare_command(CLI::App& cli, const GlobalOptions&) {
  CLI::App* sub = cli.add_subcommand(
      "prepare", "Extract speech features, model joints and phase labels of every take of a dataset folder (NAME.wav + "
                 "NAME.bvh/.fbx [+ NAME.tsv/.eaf/.anvil], or GENEA's Audio/ + Motion/) into a training cache");
  auto args = std::make_shared<PrepareArgs>();
  sub->add_option("data_dir", args->data_dir, "dataset folder")->required()->check(CLI::ExistingDirectory);
  sub->add_option("-o,--output", args->cache_dir, "cache folder to write")->required()->check(kNonEmptyPath);
  sub->add_option("-c,--config", args->config, "TOML config (default: the built-in paper settings)")
      ->check(CLI::ExistingFile);
  sub->add_option("--joint-map", args->joint_map, "joint map: a name (configs/joint_maps/NAME.toml: cmu, genea2020, "
                                                  "synthetic) or a .toml path (default: the config's [data] joint_map)");
  return {sub, [args] { return run_prepare(*args); }, false};
}

}  // namespace gesturecl::app
