#include "train/schedule.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>

#include "nn/checkpoint.hpp"

namespace gesturecl::train {

namespace fs = std::filesystem;

const std::vector<std::string> kStages = {"classifier", "pretrain", "phase_pretrain", "motion_pretrain",
                                          "adversarial"};

namespace {

// The generator's training batches; refused when there are none.
BatchList checked_training_batches(const data::DatasetCache& cache, int B, int T) {
  BatchList batches = training_batches(cache.takes, cache.validation, B, T, false);
  if (batches.empty()) {
    throw std::runtime_error("the dataset has no run of " + std::to_string(B) + " consecutive " +
                             std::to_string(T) + "-frame windows of one take and offset outside validation "
                             "([train] batch " + std::to_string(B) + " is too large for its takes)");
  }
  return batches;
}

}  // namespace

int batch_share(int B, int P) {
  if (B % P != 0) {
    throw std::runtime_error("[train] batch " + std::to_string(B) + " does not split into " + std::to_string(P) +
                             " equal shares (data-parallel training runs the same global batch on " +
                             std::to_string(P) + " ranks; use a batch that is a multiple of the rank count)");
  }
  return B / P;
}

TrainRun::TrainRun(Context& ctx_, const config::Config& config_, data::DatasetCache cache_, const std::string& run_dir,
                   const TrainOptions& options_, nn::Replicas* replicas_, const GeneratorMeasure* held_out_)
    : ctx(ctx_),
      config(config_),
      replicas(nn::distributed(replicas_) ? replicas_ : nullptr),
      cache(std::move(cache_)),
      T(config_.networks.frames),
      B(config_.train.batch),
      shard(batch_share(B, ranks())),
      train_batches(checked_training_batches(cache, B, T)),
      dir(run_dir, rank() == 0),
      options(options_),
      nets(ctx_, config_.networks),
      steps(ctx_, nets, config_, cache.normalisation, replicas),
      held_out(held_out_) {
  nets.init(config.seed);
  nets.set_replicas(replicas);
  classifier_batches = training_batches(cache.takes, cache.validation, B, T, true);
  validation = validation_batches(cache.takes, cache.validation, B, T);
}

nlohmann::json TrainRun::validate(nn::Generator& g, std::string& line) {
  line.clear();
  if (held_out == nullptr) return nullptr;
  nlohmann::json m = held_out->measure(ctx, g);
  line = held_out->line(m);
  return m;
}

void TrainRun::load_batch(BatchOrder& order, const BatchList& list, long step, DeviceBatch& b, int classes) {
  const data::WindowOptions o = data::window_options(config);
  const std::vector<data::Window>& all = list[order.at(step)];
  if (replicas == nullptr) {
    b.upload(ctx, data::fill_batch(all, cache.takes, cache.normalisation, classes, o));
    return;
  }
  const std::vector<data::Window> mine(all.begin() + long(rank()) * shard, all.begin() + long(rank() + 1) * shard);
  b.upload(ctx, data::fill_batch(mine, cache.takes, cache.normalisation, classes, o));
}

void TrainRun::save(const std::string& path, const std::vector<nn::Network*>& networks,
                    const nn::CheckpointInfo& i, const std::vector<nn::StateTensor>& extra) {
  if (dir.writer()) nn::save_checkpoint(path, networks, i, extra);
  if (replicas) replicas->barrier();
}

void TrainRun::remove(const std::string& path) {
  std::error_code ec;
  if (dir.writer()) fs::remove(path, ec);
  if (replicas) replicas->barrier();
}

double TrainRun::agreed(double x) {
  if (replicas == nullptr) return x;
  std::vector<float> v = {float(x)};
  replicas->sum(v, 1.0f / float(ranks()));
  return double(v[0]);
}

nn::CheckpointInfo TrainRun::info(const std::string& stage, long step) const {
  nn::CheckpointInfo i;
  i.config = config.text.empty() ? "# the built-in defaults (configs/paper.toml)\n" : config.text;
  i.stage = stage;
  i.step = step;
  i.normalisation = data::normalisation_json(cache.normalisation);
  if (!provenance.is_null()) i.provenance = provenance.dump();
  return i;
}

std::vector<float> TrainRun::read_checked(const std::string& stage, long step,
                                          const std::vector<std::pair<int, std::string>>& watched,
                                          const WatchedOptimizers& optimizers) {
  std::vector<float> v = steps.read_values();
  for (const auto& [opt, network] : optimizers) {
    const std::string tensor = opt->nonfinite_gradient();
    if (!tensor.empty()) {
      throw std::runtime_error("stage " + stage + ", step " + std::to_string(step + 1) + ": the gradient of the " +
                               network + "'s " + tensor + " is not finite (NaN or infinite); stopped before saving "
                               "this step (the last checkpoint, " + dir.resume() + " or the last stage result, is kept)");
    }
  }
  for (const auto& [slot, name] : watched) {
    if (!std::isfinite(v[size_t(slot)])) {
      throw std::runtime_error("stage " + stage + ", step " + std::to_string(step + 1) + ": the " + name +
                               " is " + std::to_string(v[size_t(slot)]) + "; stopped (the last checkpoint, " +
                               dir.resume() + " or the last stage result, is kept)");
    }
  }
  return v;
}

bool TrainRun::stage_done(const std::string& stage) const { return fs::exists(dir.stage_result(stage)); }

void TrainRun::require(const std::string& stage, const std::vector<nn::Network*>& networks) {
  if (!stage_done(stage)) {
    throw std::runtime_error(dir.stage_result(stage) + ": missing; stage " + stage +
                             " has not run in this folder (run it first, e.g. --stages " + stage + ")");
  }
  nn::load_checkpoint(dir.stage_result(stage), networks);
}

long TrainRun::resume_point(const std::string& stage, const std::vector<nn::Network*>& networks,
                            const std::vector<nn::StateTensor>& extra, nlohmann::json* state) {
  if (!options.resume || !fs::exists(dir.resume())) return 0;
  const nn::CheckpointInfo head = nn::read_checkpoint_info(dir.resume());
  if (head.stage != stage) return 0;
  const nn::CheckpointInfo got = nn::load_checkpoint(dir.resume(), networks, extra);
  const nlohmann::json st = got.train_state.empty() ? nlohmann::json::object() : nlohmann::json::parse(got.train_state);
  const int saved_ranks = st.is_object() ? st.value("ranks", 1) : 1;
  if (saved_ranks != ranks()) {
    throw std::runtime_error(dir.resume() + ": the checkpoint was taken with " + std::to_string(saved_ranks) +
                             " rank(s), this run has " + std::to_string(ranks()) +
                             "; --resume needs the same number (the dropout keys and batch shares depend on it)");
  }
  if (state) *state = st;
  dir.truncate_log(stage, got.step);
  std::cout << "[" << stage << "] resuming at step " << got.step + 1 << " from " << dir.resume() << "\n";
  return got.step;
}

void TrainRun::save_resume(const std::string& stage, long next_step, const std::vector<nn::Network*>& networks,
                           const std::vector<nn::StateTensor>& extra, const nlohmann::json& state) {
  nn::CheckpointInfo i = info(stage, next_step);
  nlohmann::json st = state;
  if (ranks() > 1) st["ranks"] = ranks();
  i.train_state = st.dump();
  save(dir.resume(), networks, i, extra);
}

void TrainRun::finish_stage(const std::string& stage, const std::vector<nn::Network*>& networks, long steps) {
  save(dir.stage_result(stage), networks, info(stage, steps));
  remove(dir.resume());
  for (const std::string& f : dir.scratch(stage)) remove(f);
}

bool has_phase_annotations(const data::DatasetCache& cache) {
  for (const data::PreparedTake& t : cache.takes)
    if (t.annotated_frames() > 0) return true;
  return false;
}

namespace {
bool selected(const TrainOptions& o, const std::string& stage) {
  for (const std::string& s : o.stages)
    if (s == stage) return true;
  return false;
}
}  // namespace

void run_schedule(TrainRun& run) {
  run.dir.write_text("config.toml", run.config.text.empty() ? "# the built-in defaults (configs/paper.toml)\n"
                                                            : run.config.text);
  const std::vector<void (*)(TrainRun&)> stage_fns = {run_classifier, run_pretrain, run_phase_pretrain,
                                                      run_motion_pretrain, run_adversarial};
  for (size_t i = 0; i < kStages.size(); ++i) {
    const std::string& stage = kStages[i];
    if (!selected(run.options, stage)) continue;
    if (run.options.mse_only && (stage == "phase_pretrain" || stage == "motion_pretrain" || stage == "adversarial"))
      continue;
    if (run.options.resume && run.stage_done(stage)) {
      std::cout << "[" << stage << "] done before (" << run.dir.stage_result(stage) << "), skipped\n";
      // A kill between writing the stage's result and removing its last checkpoint and
      // scratch files (finish_stage) left them: they go now, as they would have then.
      if (fs::exists(run.dir.resume()) && nn::read_checkpoint_info(run.dir.resume()).stage == stage) {
        run.remove(run.dir.resume());
      }
      for (const std::string& f : run.dir.scratch(stage))
        if (fs::exists(f)) run.remove(f);
      continue;
    }
    if (stage == "classifier" && !run.options.active[size_t(Adversary::Phase)]) {
      // Only the phase discriminator's input needs the classifier (eq. 3's first term).
      std::cout << "[classifier] left out with the phase discriminator: no later stage needs it\n";
      continue;
    }
    if (stage == "phase_pretrain" && !run.options.active[size_t(Adversary::Phase)]) continue;
    if (stage == "motion_pretrain" && !run.options.active[size_t(Adversary::Motion)]) continue;
    try {
      stage_fns[i](run);
    } catch (const BackendError& e) {
      // A failing OpenCL call (a driver fault, a device out of memory) names its call; this
      // says where the run was and what is left.
      throw BackendError("training stage " + stage + ": " + e.what() + "; stopped (the last checkpoint in " +
                         run.dir.path() + " is kept: run again with --resume to go on)");
    }
  }
  // The final model: the generator of the last generator stage and the frozen classifier.
  const bool final_adversarial = !run.options.mse_only && run.stage_done("adversarial") && selected(run.options, "adversarial");
  const bool final_mse = run.options.mse_only && run.stage_done("pretrain");
  if (final_adversarial || final_mse) {
    const std::string from = final_adversarial ? "adversarial" : "pretrain";
    const long steps = nn::load_checkpoint(run.dir.stage_result(from), {&run.nets.generator}).step;
    std::vector<nn::Network*> nets = {&run.nets.generator};
    if (run.stage_done("classifier")) {
      nn::load_checkpoint(run.dir.stage_result("classifier"), {&run.nets.phase_classifier});
      nets.push_back(&run.nets.phase_classifier);
    }
    nn::CheckpointInfo info = run.info(final_adversarial ? "adversarial" : "mse_only", steps);
    // The steps of every stage that ran, from the results themselves.
    nlohmann::json p = run.provenance.is_null() ? nlohmann::json::object() : run.provenance;
    for (const std::string& s : kStages)
      if (run.stage_done(s)) p["stage_steps"][s] = nn::read_checkpoint_info(run.dir.stage_result(s)).step;
    info.provenance = p.dump();
    run.save(run.dir.model(), nets, info);
    std::cout << "model: " << run.dir.model() << " (generator from " << from << ")\n";
  }
}

}  // namespace gesturecl::train
