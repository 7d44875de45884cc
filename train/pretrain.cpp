// Stage 2 (paper §5.2): the generator with MSE (eq. 1) against the real motion, Adam, the
// pretraining dropout rates; a snapshot of its weights every `history_every` steps, h0 (the
// initial weights) to hK (the final ones): the training history of §6.1.
#include <filesystem>
#include <iostream>
#include <sstream>

#include "nn/checkpoint.hpp"
#include "train/schedule.hpp"

namespace gesturecl::train {

void run_pretrain(TrainRun& run) {
  const std::string stage = "pretrain";
  const config::PretrainConfig& c = run.config.train.pretrain;
  nn::Generator& g = run.nets.generator;
  g.set_stage(false);
  nn::Adam opt(run.ctx, g.params(), c.learning_rate);
  const std::vector<nn::StateTensor> extra = opt.state("optim.generator");
  nlohmann::json st;
  const long first = run.resume_point(stage, {&g}, extra, &st);
  if (first > 0) {
    opt.set_steps(st.at("adam_steps").get<int>());
  } else {
    // A new history: the snapshots of an earlier pretraining in this folder go.
    if (run.dir.writer())
      for (int k = 0; std::filesystem::exists(run.dir.history(k)); ++k) std::filesystem::remove(run.dir.history(k));
    run.save(run.dir.history(0), {&g}, run.info("history", 0));  // then every rank waits for rank 0
  }
  BatchOrder order(run.train_batches.size(), run.config.seed, 2);
  DeviceBatch b(run.ctx);
  Progress progress(stage, c.steps, first, run.config.train.log_every);
  std::cout << "[" << stage << "] " << c.steps << " steps over " << run.train_batches.size() << " batches of "
            << run.B << ", a history snapshot every " << c.history_every << "\n";
  for (long s = first; s < c.steps; ++s) {
    run.load_batch(order, run.train_batches, s, b, run.nets.phase_classifier.classes());
    run.steps.mse_step(g, opt, b, {run.config.seed, std::uint32_t(s), 200000u});
    const std::vector<float> v = run.read_checked(stage, s, {{kMseLoss, "MSE"}}, {{&opt, "generator"}});
    nlohmann::json line = {{"stage", stage}, {"step", s + 1}, {"mse", v[kMseLoss]}, {"lr", opt.lr}, {"wall_s", progress.step_seconds(s)}};
    std::string val;
    if (progress.due(s)) line["validation"] = run.validate(g, val);
    run.dir.log(line);
    const bool last = s + 1 == c.steps;
    if ((s + 1) % c.history_every == 0 || last) {
      const int k = int((s + 1 + c.history_every - 1) / c.history_every);
      run.save(run.dir.history(k), {&g}, run.info("history", s + 1));
    }
    if (progress.due(s)) {
      std::ostringstream nums;
      nums << "MSE " << v[kMseLoss] << (val.empty() ? "" : "  ") << val;
      progress.line(s, nums.str());
    }
    if ((s + 1) % run.config.train.checkpoint_every == 0 && !last) {
      run.save_resume(stage, s + 1, {&g}, extra, {{"adam_steps", opt.steps()}});
    }
  }
  run.finish_stage(stage, {&g}, c.steps);
  std::cout << "[" << stage << "] done: " << run.dir.history_count() << " history snapshots (h0 .. h"
            << run.dir.history_count() - 1 << ")\n";
}

}  // namespace gesturecl::train
