// `gesturecl train CACHE -o RUN_DIR [-c CONFIG] [--stages LIST] [--without LIST] [--mse-only]
// [--resume]`: the paper's training schedule (train/schedule.hpp) over a prepared dataset.
// Under `mpirun -np N` the schedule runs data-parallel on N ranks (train/distributed.hpp).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/command.hpp"
#include "io/text.hpp"
#include "io/atomic_file.hpp"
#include "backend/context.hpp"
#include "config/config.hpp"
#include "data/windows.hpp"
#include "eval/held_out.hpp"
#include "train/distributed.hpp"
#include "train/provenance.hpp"
#include "train/schedule.hpp"

namespace gesturecl::app {

namespace {

struct TrainArgs {
  std::string cache, run_dir, config;
  std::string stages;   // comma-separated subset of the five stages; empty: all
  std::string without;  // comma-separated discriminators to drop from eq. 3
  bool mse_only = false;
  bool resume = false;
};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

int train_in_world(const GlobalOptions& global, const TrainArgs& args, train::Distributed& dist);

// A null stream for the ranks other than 0: one progress line per step, not N.
struct QuietStdout {
  explicit QuietStdout(bool on) : saved(on ? std::cout.rdbuf(nullptr) : nullptr), on_(on) {}
  ~QuietStdout() {
    if (on_) std::cout.rdbuf(saved);
  }
  std::streambuf* saved;
  bool on_;
};

int run_train(const GlobalOptions& global, const TrainArgs& args) {
  train::Distributed dist;
  if (!dist.active()) return train_in_world(global, args, dist);
  const train::World& w = dist.world();
  try {
    QuietStdout quiet(w.rank != 0);
    return train_in_world(global, args, dist);
  } catch (const std::exception& e) {
    // The other ranks wait in their next sum: end them all, with this rank's reason.
    std::cerr << "gesturecl train: rank " << w.rank << " of " << w.size << ": " << e.what()
              << "\ngesturecl train: stopping every rank (MPI_Abort); the last checkpoint in " << args.run_dir
              << " is kept\n";
    std::cerr.flush();
    dist.abort(1);
  }
}

int train_in_world(const GlobalOptions& global, const TrainArgs& args, train::Distributed& dist) {
  namespace fs = std::filesystem;
  const train::World& world = dist.world();
  if (args.run_dir.empty()) throw std::runtime_error("-o: the run folder is empty ('')");
  config::Config config = args.config.empty() ? config::default_config() : config::load_config(args.config);
  train::TrainOptions options;
  options.resume = args.resume;
  options.mse_only = args.mse_only;
  if (!args.stages.empty()) {
    options.stages.clear();
    for (const std::string& s : split_list(args.stages)) {
      bool known = false;
      for (const std::string& k : train::kStages) known = known || k == s;
      if (!known) throw std::runtime_error("--stages: unknown stage '" + s + "' (the stages: classifier, pretrain, "
                                           "phase_pretrain, motion_pretrain, adversarial)");
      options.stages.push_back(s);
    }
  }
  for (const std::string& w : split_list(args.without)) {
    bool known = false;
    for (int k = 0; k < train::kAdversaries; ++k) {
      if (w == train::adversary_name(train::Adversary(k))) {
        options.active[size_t(k)] = false;
        known = true;
      }
    }
    if (!known) throw std::runtime_error("--without: unknown discriminator '" + w + "' (phase, motion, minibatch, displacement)");
  }
  // Refuse before any work what would fail later: no discriminator left, a cache of another
  // layout, a run folder of another config on --resume.
  data::DatasetCache cache = data::read_cache(args.cache);
  bool unannotated = false;
  if (options.active[size_t(train::Adversary::Phase)] && !train::has_phase_annotations(cache)) {
    options.active[size_t(train::Adversary::Phase)] = false;
    unannotated = true;
  }
  const bool phase = options.active[size_t(train::Adversary::Phase)];
  for (const std::string& s : options.stages) {
    // Only stages asked for by name: without --stages the schedule leaves these two out itself.
    if (!args.stages.empty() && !phase && (s == "classifier" || s == "phase_pretrain")) {
      throw std::runtime_error("--stages " + s + ": " +
                               (unannotated ? args.cache + " has no phase annotations, so there is no phase classifier "
                                                           "or phase discriminator to train"
                                            : std::string("the phase discriminator is left out (--without phase)")));
    }
  }
  if (!options.mse_only) train::adversarial_weights(config.train.adversarial, options.active);
  if (cache.normalisation.speech_mean.size() != size_t(config.networks.generator.speech_features) ||
      cache.normalisation.motion_mean.size() != size_t(3 * config.networks.generator.joints)) {
    throw std::runtime_error(args.cache + ": the cache has " + std::to_string(cache.normalisation.speech_mean.size()) +
                             " speech and " + std::to_string(cache.normalisation.motion_mean.size()) +
                             " motion features, the config " + std::to_string(config.networks.generator.speech_features) +
                             " and " + std::to_string(3 * config.networks.generator.joints));
  }
  const std::string resolved = config.text.empty() ? "# the built-in defaults (configs/paper.toml)\n" : config.text;
  const fs::path stored = fs::path(args.run_dir) / "config.toml";
  if (args.resume && fs::exists(stored)) {
    if (io::read_small_file(stored.string(), "the run's config.toml") != resolved) {
      throw std::runtime_error(stored.string() + ": the run folder was made with another config; --resume needs the "
                               "same one (or use a new folder)");
    }
  }
  if (dist.active()) train::batch_share(config.train.batch, world.size);  // before any device work
  const DeviceInfo device = dist.active() ? select_device_for_rank(global.device, world.local_rank)
                                          : select_device_from_env(global.device);
  Context ctx(device, device_tuning(device));
  std::cout << "train: " << args.cache << " (" << io::count(long(cache.takes.size()), "take") << ") -> " << args.run_dir << " on "
            << ctx.device().device_name << ", config " << config.source << "\n";
  if (dist.active()) {
    std::cout << "train: data-parallel on " << world.size << " ranks (MPI), each with " << config.train.batch / world.size
              << " of every batch of " << config.train.batch << "\n";
    std::cerr << "train: rank " << world.rank << " of " << world.size << " (local " << world.local_rank << ") on "
              << ctx.device().label() << "\n";
  }
  if (unannotated) {
    std::cout << "train: " << args.cache << " has no phase annotations: the phase classifier and the phase "
              << "discriminator are left out (as --without phase), eq. 3 renormalised over the others\n";
  }
  const nlohmann::json provenance = train::training_provenance(ctx.device(), args.cache, cache, world.size);
  // The generator measured on the validation segments as `generate` would write them, at every log step.
  const eval::Validation held_out(cache.takes, cache.validation, cache.normalisation, data::window_options(config));
  train::TrainRun run(ctx, config, std::move(cache), args.run_dir, options, dist.replicas(),
                      held_out.empty() ? nullptr : &held_out);
  run.provenance = provenance;
  run.dir.write_text("dataset.txt", fs::absolute(args.cache).string() + "\n");  // what eval reads by default
  run_schedule(run);
  if (dist.active()) std::cout << "train: rank 0: " << dist.traffic().describe() << "\n";
  return 0;
}

}  // namespace

Command add_train_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand(
      "train", "Train the model on a prepared dataset with the paper's schedule: classifier, generator pretraining, "
               "phase and motion discriminator pretraining, adversarial training; under mpirun -np N, data-parallel on "
               "N ranks, one device each");
  auto args = std::make_shared<TrainArgs>();
  sub->add_option("cache", args->cache, "a prepared dataset (gesturecl prepare)")->required()->check(CLI::ExistingDirectory);
  sub->add_option("-o,--output", args->run_dir, "run folder to write (checkpoints, history, metrics, model)")
      ->required()->check(kNonEmptyPath);
  sub->add_option("-c,--config", args->config, "TOML config (default: the built-in paper settings)")->check(CLI::ExistingFile);
  sub->add_option("--stages", args->stages, "comma-separated stages to run, in schedule order: classifier, pretrain, "
                                            "phase_pretrain, motion_pretrain, adversarial (default all)");
  sub->add_option("--without", args->without, "comma-separated discriminators to drop from eq. 3 (phase, motion, "
                                              "minibatch, displacement); the other weights renormalise");
  sub->add_flag("--mse-only", args->mse_only, "stop after generator pretraining; its generator is the final model");
  sub->add_flag("--resume", args->resume, "continue from the run folder's last checkpoint (same config)");
  return {sub, [&global, args] { return run_train(global, *args); }, false};
}

}  // namespace gesturecl::app
