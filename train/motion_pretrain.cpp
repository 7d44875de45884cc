// Stage 4 (paper §6.2): the motion-realism discriminator in a plain GAN against a new, freshly
// initialised generator (discarded afterwards): per step the discriminator on real (1) and
// generated (0) windows, then one generator step on its BCE against 1; RMSprop for both.
#include <iostream>
#include <sstream>

#include "nn/checkpoint.hpp"
#include "train/schedule.hpp"

namespace gesturecl::train {

void run_motion_pretrain(TrainRun& run) {
  const std::string stage = "motion_pretrain";
  const config::MotionPretrainConfig& c = run.config.train.motion_pretrain;
  nn::Generator fresh(run.ctx, run.config.networks.generator);
  fresh.init(run.config.seed + 4);  // not the schedule's generator: another seed
  fresh.set_stage(false);
  fresh.bn.set_replicas(run.replicas);
  nn::MotionDiscriminator& d = run.nets.motion_discriminator;
  nn::RmsProp dopt(run.ctx, d.params(), c.discriminator_learning_rate);
  nn::RmsProp gopt(run.ctx, fresh.params(), c.generator_learning_rate);
  std::vector<nn::StateTensor> extra = dopt.state("optim.motion_discriminator");
  for (const nn::StateTensor& t : gopt.state("optim.fresh_generator")) extra.push_back(t);
  const long first = run.resume_point(stage, {&fresh, &d}, extra, nullptr);
  std::array<bool, kAdversaries> only{};
  only[size_t(Adversary::Motion)] = true;
  const auto weights = adversarial_weights(run.config.train.adversarial, only);
  BatchOrder order(run.train_batches.size(), run.config.seed, 4);
  DeviceBatch b(run.ctx);
  Progress progress(stage, c.steps, first, run.config.train.log_every);
  std::cout << "[" << stage << "] " << c.steps << " steps of a plain GAN against a fresh generator\n";
  const int a = int(Adversary::Motion);
  for (long s = first; s < c.steps; ++s) {
    run.load_batch(order, run.train_batches, s, b, run.nets.phase_classifier.classes());
    const nn::RngKey key{run.config.seed, std::uint32_t(s), 400000u};
    run.steps.generate(fresh, b, key);
    run.steps.discriminator_step(Adversary::Motion, dopt, b, key);
    run.steps.generator_step(fresh, gopt, b, weights, key);
    const std::vector<float> v = run.read_checked(stage, s, {{kDiscLossReal + 2 * a, "motion discriminator's BCE (real)"},
                                                             {kDiscLossFake + 2 * a, "motion discriminator's BCE (generated)"},
                                                             {kGenLossPer + a, "generator's BCE"}},
                                                  {{&dopt, "motion discriminator"}, {&gopt, "fresh generator"}});
    run.dir.log({{"stage", stage}, {"step", s + 1}, {"loss_real", v[size_t(kDiscLossReal + 2 * a)]},
                 {"loss_fake", v[size_t(kDiscLossFake + 2 * a)]}, {"acc_real", v[size_t(kDiscAccReal + 2 * a)]},
                 {"acc_fake", v[size_t(kDiscAccFake + 2 * a)]}, {"generator_loss", v[size_t(kGenLossPer + a)]},
                 {"lr_d", dopt.lr}, {"lr_g", gopt.lr}, {"wall_s", progress.step_seconds(s)}});
    if (progress.due(s)) {
      std::ostringstream nums;
      nums << "D acc real " << v[size_t(kDiscAccReal + 2 * a)] << " generated " << v[size_t(kDiscAccFake + 2 * a)]
           << "  G BCE " << v[size_t(kGenLossPer + a)];
      progress.line(s, nums.str());
    }
    if ((s + 1) % run.config.train.checkpoint_every == 0 && s + 1 < c.steps) {
      run.save_resume(stage, s + 1, {&fresh, &d}, extra, nlohmann::json::object());
    }
  }
  run.finish_stage(stage, {&d}, c.steps);
}

}  // namespace gesturecl::train
