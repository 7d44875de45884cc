// Stage 3 (paper §6.1): the phase discriminator against the generator's training history. Real
// windows -> frozen classifier -> (class probabilities + F0), target 1; windows of the current
// history snapshot (inference mode) -> classifier -> target 0. When the discriminator's
// accuracy (the mean of its real and generated accuracies on the batch) is >= 70 % for three
// batches in a row, the generator moves to the next snapshot; the stage ends when the last
// snapshot has passed the same test, or with a warning at max_steps. The generator is never
// updated here.
#include <iostream>
#include <sstream>

#include "nn/checkpoint.hpp"
#include "train/schedule.hpp"

namespace gesturecl::train {

void run_phase_pretrain(TrainRun& run) {
  const std::string stage = "phase_pretrain";
  const config::PhasePretrainConfig& c = run.config.train.phase_pretrain;
  run.require("classifier", {&run.nets.phase_classifier});
  const int K = run.dir.history_count();
  if (K == 0) {
    throw std::runtime_error(run.dir.history(0) + ": missing; the training history comes from stage pretrain "
                             "(run it first, e.g. --stages pretrain)");
  }
  nn::Generator& g = run.nets.generator;
  nn::PhaseDiscriminator& d = run.nets.phase_discriminator;
  nn::RmsProp opt(run.ctx, d.params(), c.learning_rate);
  const std::vector<nn::StateTensor> extra = opt.state("optim.phase_discriminator");
  HistoryRule rule(K, c.accuracy, c.streak);
  nlohmann::json st;
  const long first = run.resume_point(stage, {&d}, extra, &st);
  if (first > 0) rule.restore(st.at("history").get<int>(), st.at("streak").get<int>(), false);
  nn::load_checkpoint(run.dir.history(rule.index()), {&g});
  BatchOrder order(run.train_batches.size(), run.config.seed, 3);
  DeviceBatch b(run.ctx);
  Progress progress(stage, c.max_steps, first, run.config.train.log_every);
  std::cout << "[" << stage << "] " << K << " history snapshots; upgrade at accuracy >= " << c.accuracy << " for "
            << c.streak << " batches in a row; at most " << c.max_steps << " steps\n";
  const int a = int(Adversary::Phase);
  long s = first;
  for (; s < c.max_steps && !rule.done(); ++s) {
    run.load_batch(order, run.train_batches, s, b, run.nets.phase_classifier.classes());
    const nn::RngKey key{run.config.seed, std::uint32_t(s), 300000u};
    run.steps.generate(g, b, key, false);
    run.steps.discriminator_step(Adversary::Phase, opt, b, key);
    const std::vector<float> v = run.read_checked(stage, s, {{kDiscLossReal + 2 * a, "phase discriminator's BCE (real)"},
                                                             {kDiscLossFake + 2 * a, "phase discriminator's BCE (generated)"}},
                                                  {{&opt, "phase discriminator"}});
    const float acc_real = v[size_t(kDiscAccReal + 2 * a)], acc_fake = v[size_t(kDiscAccFake + 2 * a)];
    const double acc = 0.5 * (double(acc_real) + double(acc_fake));
    const int used = rule.index();
    const bool moved = rule.update(acc);
    run.dir.log({{"stage", stage}, {"step", s + 1}, {"history", used}, {"loss_real", v[size_t(kDiscLossReal + 2 * a)]},
                 {"loss_fake", v[size_t(kDiscLossFake + 2 * a)]}, {"acc_real", acc_real}, {"acc_fake", acc_fake},
                 {"accuracy", acc}, {"lr", opt.lr}, {"wall_s", progress.step_seconds(s)}});
    if (moved && !rule.done()) {
      nn::load_checkpoint(run.dir.history(rule.index()), {&g});
      std::cout << "[" << stage << "] step " << s + 1 << ": accuracy " << acc << ", generator upgraded to h"
                << rule.index() << "\n";
    }
    if (progress.due(s)) {
      std::ostringstream nums;
      nums << "h" << used << "  D acc real " << acc_real << " generated " << acc_fake;
      progress.line(s, nums.str());
    }
    if ((s + 1) % run.config.train.checkpoint_every == 0 && !rule.done()) {
      run.save_resume(stage, s + 1, {&d}, extra, {{"history", rule.index()}, {"streak", rule.streak()}});
    }
  }
  if (rule.done()) {
    std::cout << "[" << stage << "] done at step " << s << ": the last snapshot h" << K - 1 << " passed\n";
    run.dir.log({{"stage", stage}, {"summary", true}, {"steps", s}, {"completed", true}});
  } else {
    std::cout << "[" << stage << "] warning: stopped at max_steps " << c.max_steps << " at snapshot h" << rule.index()
              << " of " << K - 1 << " (the discriminator did not reach " << c.accuracy << " on the later snapshots)\n";
    run.dir.log({{"stage", stage}, {"summary", true}, {"steps", s}, {"completed", false}, {"history", rule.index()},
                 {"warning", "max_steps reached before the last snapshot passed"}});
  }
  run.finish_stage(stage, {&d}, s);
}

}  // namespace gesturecl::train
