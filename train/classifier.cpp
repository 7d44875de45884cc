// Stage 1 (paper §4.2): the phase classifier on the annotated training windows — the offsets of
// the 16 arm joints (+ F0) of real motion, per-frame softmax cross-entropy that skips
// unannotated frames, Adam — with model selection by the support-weighted F1 on the validation
// split; the best weights are the stage's result and stay frozen for every later stage.
#include <filesystem>
#include <iostream>
#include <sstream>

#include "nn/checkpoint.hpp"
#include "train/schedule.hpp"

namespace gesturecl::train {

Confusion evaluate_classifier(TrainRun& run) {
  nn::PhaseClassifier& cls = run.nets.phase_classifier;
  const int C = cls.classes();
  Confusion conf(C);
  DeviceBatch b(run.ctx);
  const data::WindowOptions o = data::window_options(run.config);
  for (const auto& windows : run.validation) {
    const data::Batch host = data::fill_batch(windows, run.cache.takes, run.cache.normalisation, C, o);
    b.upload(run.ctx, host);
    const std::vector<float> p = run.steps.classify(b.motion, b).download();
    for (size_t r = 0; r < host.labels.size(); ++r) {
      int best = 0;
      for (int c = 1; c < C; ++c)
        if (p[r * size_t(C) + size_t(c)] > p[r * size_t(C) + size_t(best)]) best = c;
      conf.add(best, host.labels[r]);
    }
  }
  return conf;
}

void run_classifier(TrainRun& run) {
  const std::string stage = "classifier";
  const config::ClassifierTrainConfig& c = run.config.train.classifier;
  nn::PhaseClassifier& cls = run.nets.phase_classifier;
  const int C = cls.classes();
  if (run.classifier_batches.empty()) {
    throw std::runtime_error("stage classifier: the dataset has no annotated training batch (phase annotations "
                             "are needed: NAME.tsv, .eaf or .anvil beside the takes)");
  }
  nn::Adam opt(run.ctx, cls.params(), c.learning_rate);
  // "balanced": weight_c = frames / (C * frames_c) over the annotated training frames.
  std::vector<float> w(size_t(C), 1.0f);
  if (c.class_weights == "balanced") {
    std::vector<double> count(size_t(C), 0.0);
    double total = 0;
    for (const data::PreparedTake& t : run.cache.takes)
      for (int l : (C == 6 ? t.phase6 : t.phase4))
        if (l >= 0) { count[size_t(l)] += 1; total += 1; }
    for (int k = 0; k < C; ++k) w[size_t(k)] = count[size_t(k)] > 0 ? float(total / (C * count[size_t(k)])) : 1.0f;
  }
  Buffer<float> weights(run.ctx, w);
  const std::string best_path = run.dir.scratch(stage).at(0);

  nlohmann::json st;
  const std::vector<nn::StateTensor> extra = opt.state("optim.phase_classifier");
  const long first = run.resume_point(stage, {&cls}, extra, &st);
  double best = -1;
  if (first > 0) {
    opt.set_steps(st.at("adam_steps").get<int>());
    best = st.at("best_f1").get<double>();
  }
  BatchOrder order(run.classifier_batches.size(), run.config.seed, 1);
  DeviceBatch b(run.ctx);
  Progress progress(stage, c.steps, first, run.config.train.log_every);
  std::cout << "[" << stage << "] " << c.steps << " steps over " << run.classifier_batches.size()
            << " annotated batches of " << run.B << ", " << C << " classes, " << run.validation.size()
            << " validation batches\n";
  for (long s = first; s < c.steps; ++s) {
    run.load_batch(order, run.classifier_batches, s, b, C);
    run.steps.classifier_step(opt, b, {run.config.seed, std::uint32_t(s), 100000u},
                              c.class_weights == "balanced" ? &weights : nullptr);
    const std::vector<float> v = run.read_checked(stage, s, {{kClassifierLoss, "classifier cross-entropy"}}, {{&opt, "phase classifier"}});
    nlohmann::json line = {{"stage", stage}, {"step", s + 1}, {"loss", v[kClassifierLoss]},
                           {"lr", opt.lr}, {"wall_s", progress.step_seconds(s)}};
    std::ostringstream nums;
    nums << "CE " << v[kClassifierLoss];
    if (((s + 1) % c.validate_every == 0 || s + 1 == c.steps) && !run.validation.empty()) {
      // Every rank scores the whole validation split; the mean makes their decision one.
      const double f1 = run.agreed(evaluate_classifier(run).weighted_f1());
      line["validation_weighted_f1"] = f1;
      nums << "  val F1 " << f1;
      if (f1 > best) {
        best = f1;
        run.save(best_path, {&cls}, run.info(stage, s + 1));
      }
    }
    run.dir.log(line);
    if (progress.due(s)) progress.line(s, nums.str());
    if ((s + 1) % run.config.train.checkpoint_every == 0 && s + 1 < c.steps) {
      run.save_resume(stage, s + 1, {&cls}, extra, {{"adam_steps", opt.steps()}, {"best_f1", best}});
    }
  }
  if (best >= 0) {
    nn::load_checkpoint(best_path, {&cls});
  } else {
    std::cout << "[" << stage << "] no validation windows: the last weights are kept (no model selection)\n";
  }
  run.finish_stage(stage, {&cls}, c.steps);  // removes best_path too
  if (!run.validation.empty()) {
    const Confusion conf = evaluate_classifier(run);
    std::cout << "[" << stage << "] validation (" << conf.total() << " annotated frames), Table 2's layout:\n"
              << f1_table(conf);
    nlohmann::json summary = {{"stage", stage}, {"summary", true}, {"validation_weighted_f1", conf.weighted_f1()},
                              {"validation_accuracy", conf.accuracy()}};
    std::vector<double> per;
    for (int k = 0; k < C; ++k) per.push_back(conf.f1(k));
    summary["validation_f1_per_class"] = per;
    run.dir.log(summary);
  }
}

}  // namespace gesturecl::train
