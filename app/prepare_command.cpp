// `gesturecl prepare DATA_DIR -o CACHE [-c CONFIG] [--joint-map MAP]`: extracts the speech
// features, the model joints and the phase labels of every take once (train/dataset_cache.hpp),
// with a line per take; a take that fails is reported and skipped, the others are kept.
#include <iostream>

#include "app/commands.hpp"
#include "train/dataset_cache.hpp"

namespace gesturecl::app {

int run_prepare(const std::string& data_dir, const std::string& cache_dir, const std::string& config_path,
                const std::string& joint_map) {
  const train::Config config = config_path.empty() ? train::default_config() : train::load_config(config_path);
  const std::string map_path = train::joint_map_path(config, joint_map.empty() ? config.data.joint_map : joint_map);
  const data::JointMap map = train::load_joint_map(map_path);
  std::cout << "prepare: " << data_dir << " -> " << cache_dir << " (joint map '" << map.name << "', " << map_path
            << ")" << std::endl;
  const train::DatasetCache c = train::prepare_dataset(
      data_dir, cache_dir, config, map, [](const std::string& line) { std::cout << "  " << line << std::endl; });
  long frames = 0, annotated = 0;
  for (const auto& t : c.takes) {
    frames += t.frames;
    annotated += t.annotated_frames();
  }
  std::cout << "prepare: " << c.takes.size() << " takes, " << frames / 100.0 << " s (" << annotated / 100.0
            << " s annotated), " << c.skipped.size() << " skipped, " << c.validation.size()
            << " validation segments -> " << cache_dir << "/dataset.json" << std::endl;
  return 0;
}

}  // namespace gesturecl::app
