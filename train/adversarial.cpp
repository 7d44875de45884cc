// Stage 5 (paper §7.1, §7.2): the generator from the end of pretraining, with the adversarial
// dropout rates, against the four discriminators — phase and motion continued from stages 3
// and 4, displacement and minibatch fresh — with RMSprop everywhere. Per step: generate; each
// active discriminator on real (1) and generated (0) windows; one generator step on eq. 3
// (weights 2:4:4:1 over the active ones; the phase path through the frozen classifier); and
// after every second step one objective step (MSE + continuity + fingers).
#include <iostream>
#include <memory>
#include <sstream>

#include "nn/checkpoint.hpp"
#include "train/schedule.hpp"

namespace gesturecl::train {

void run_adversarial(TrainRun& run) {
  const std::string stage = "adversarial";
  const config::AdversarialConfig& c = run.config.train.adversarial;
  const auto& active = run.options.active;
  nn::Networks& n = run.nets;
  run.require("pretrain", {&n.generator});
  if (active[size_t(Adversary::Phase)]) {
    run.require("classifier", {&n.phase_classifier});
    run.require("phase_pretrain", {&n.phase_discriminator});
  } else if (run.stage_done("classifier")) {
    run.require("classifier", {&n.phase_classifier});
  }
  if (active[size_t(Adversary::Motion)]) run.require("motion_pretrain", {&n.motion_discriminator});
  n.generator.set_stage(true);
  const auto weights = adversarial_weights(c, active);

  nn::RmsProp gopt(run.ctx, n.generator.params(), c.generator_learning_rate);
  std::vector<std::unique_ptr<nn::RmsProp>> dopt(kAdversaries);
  std::vector<nn::StateTensor> extra = gopt.state("optim.generator");
  std::unique_ptr<nn::RmsProp> oopt;
  if (c.objective_optimizer == config::AdversarialConfig::ObjectiveOptimizer::Own) {
    oopt = std::make_unique<nn::RmsProp>(run.ctx, n.generator.params(), c.generator_learning_rate);
    for (const nn::StateTensor& t : oopt->state("optim.objective")) extra.push_back(t);
  }
  for (int k = 0; k < kAdversaries; ++k) {
    if (!active[size_t(k)]) continue;
    nn::Discriminator& d = run.steps.discriminator(static_cast<Adversary>(k));
    dopt[size_t(k)] = std::make_unique<nn::RmsProp>(run.ctx, d.params(), c.discriminator_learning_rate);
    for (const nn::StateTensor& t : dopt[size_t(k)]->state("optim." + d.name())) extra.push_back(t);
  }
  std::array<nn::Optimizer*, kAdversaries> disc_opts{};
  for (int k = 0; k < kAdversaries; ++k) disc_opts[size_t(k)] = dopt[size_t(k)].get();
  TrainRun::WatchedOptimizers optimizers = {{&gopt, "generator"}};
  if (oopt) optimizers.push_back({oopt.get(), "generator (objective step)"});
  for (int k = 0; k < kAdversaries; ++k)
    if (dopt[size_t(k)]) optimizers.push_back({dopt[size_t(k)].get(), std::string(adversary_name(Adversary(k))) + " discriminator"});
  // Which discriminators sit this step out (their accuracy on the last step's batches was above
  // the ceiling); the resume checkpoint keeps it.
  std::array<bool, kAdversaries> held{};
  nlohmann::json state;
  const long first = run.resume_point(stage, n.all(), extra, &state);
  if (state.contains("held"))
    for (int k = 0; k < kAdversaries; ++k) held[size_t(k)] = state["held"][size_t(k)].get<bool>();
  BatchOrder order(run.train_batches.size(), run.config.seed, 5);
  DeviceBatch b(run.ctx);
  Progress progress(stage, c.steps, first, run.config.train.log_every);
  std::cout << "[" << stage << "] " << c.steps << " steps; eq. 3 weights";
  for (int k = 0; k < kAdversaries; ++k) std::cout << " " << adversary_name(Adversary(k)) << " " << weights[size_t(k)];
  std::cout << "; an objective step every " << c.objective_every << "\n";

  std::vector<std::pair<int, std::string>> watched = {{kMseLoss, "objective MSE"}};
  for (int k = 0; k < kAdversaries; ++k) {
    if (!active[size_t(k)]) continue;
    const std::string name = adversary_name(Adversary(k));
    watched.push_back({kDiscLossReal + 2 * k, name + " discriminator's BCE (real)"});
    watched.push_back({kDiscLossFake + 2 * k, name + " discriminator's BCE (generated)"});
    watched.push_back({kGenLossPer + k, "generator's BCE through the " + name + " discriminator"});
  }
  for (long s = first; s < c.steps; ++s) {
    run.load_batch(order, run.train_batches, s, b, n.phase_classifier.classes());
    const bool objective = run.steps.adversarial_step(n.generator, gopt, disc_opts, b, weights, s, oopt.get(), held);
    const std::vector<float> v = run.read_checked(stage, s, watched, optimizers);
    nlohmann::json line = {{"stage", stage}, {"step", s + 1}, {"lr_g", gopt.lr}, {"lr_d", c.discriminator_learning_rate},
                           {"wall_s", progress.step_seconds(s)}};
    double g_loss = 0;
    std::ostringstream nums;
    nums.precision(3);
    for (int k = 0; k < kAdversaries; ++k) {
      if (!active[size_t(k)]) continue;
      const std::string name = adversary_name(Adversary(k));
      g_loss += double(weights[size_t(k)]) * v[size_t(kGenLossPer + k)];
      line[name] = {{"loss_real", v[size_t(kDiscLossReal + 2 * k)]}, {"loss_fake", v[size_t(kDiscLossFake + 2 * k)]},
                    {"acc_real", v[size_t(kDiscAccReal + 2 * k)]}, {"acc_fake", v[size_t(kDiscAccFake + 2 * k)]},
                    {"generator_loss", v[size_t(kGenLossPer + k)]}};
      if (held[size_t(k)]) line[name]["held"] = true;
      nums << "  " << name << " " << v[size_t(kDiscAccReal + 2 * k)] << "/" << v[size_t(kDiscAccFake + 2 * k)];
    }
    line["generator_loss"] = g_loss;
    if (objective) {
      line["mse"] = v[kMseLoss];
      line["continuity"] = v[kContinuityLoss];
      line["finger"] = v[kFingerLoss];
    }
    std::string val;
    if (progress.due(s)) line["validation"] = run.validate(n.generator, val);
    run.dir.log(line);
    if (progress.due(s)) {
      std::ostringstream head;
      head.precision(3);
      head << "G " << g_loss << "  MSE " << v[kMseLoss] << "  D acc real/gen" << nums.str() << (val.empty() ? "" : "  ") << val;
      progress.line(s, head.str());
    }
    for (int k = 0; k < kAdversaries; ++k) {
      const double accuracy = 0.5 * (v[size_t(kDiscAccReal + 2 * k)] + v[size_t(kDiscAccFake + 2 * k)]);
      held[size_t(k)] = active[size_t(k)] && accuracy > c.discriminator_ceiling;
    }
    if ((s + 1) % run.config.train.checkpoint_every == 0 && s + 1 < c.steps) {
      run.save_resume(stage, s + 1, n.all(), extra, {{"held", held}});
    }
  }
  run.finish_stage(stage, n.all(), c.steps);
}

}  // namespace gesturecl::train
