// The paper's training schedule (§4.2, §5.2, §6.1, §6.2, §7), stage by stage, over a prepared
// dataset, into a run folder (train/run_dir.hpp). Each stage is one file:
//   train/classifier.cpp       1 classifier        phase classifier on annotated windows, then frozen
//   train/pretrain.cpp         2 pretrain          generator MSE pretraining, the training history
//   train/phase_pretrain.cpp   3 phase_pretrain    phase discriminator against the history (§6.1)
//   train/motion_pretrain.cpp  4 motion_pretrain   motion discriminator in a plain GAN (§6.2)
//   train/adversarial.cpp      5 adversarial       eq. 3 with the objective step every second step
// A later stage reads the earlier stages' results from the run folder and refuses clearly when
// one is missing. Every stage checkpoints periodically and resumes (--resume) from the last
// checkpoint bit for bit: the dropout keys are (seed, step), the batch order is a function of
// (seed, stage, step), and the checkpoint holds the networks, the optimizer state and the
// counters.
//
// Data-parallel (train/distributed.hpp): with replicas, every rank runs this same schedule on
// its share of every batch; rank 0 alone writes the run folder (save/remove below, then a
// barrier, so no rank reads a file before it is whole), and a resumed run needs the same
// number of ranks (the checkpoint's train_state records it; the dropout keys depend on it).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "nn/checkpoint.hpp"
#include "nn/networks/networks.hpp"
#include "data/dataset_cache.hpp"
#include "train/generator_measure.hpp"
#include "train/metrics.hpp"
#include "train/run_dir.hpp"
#include "train/steps.hpp"

namespace gesturecl::train {

extern const std::vector<std::string> kStages;  // the five, in order

struct TrainOptions {
  std::vector<std::string> stages = kStages;  // a subset, run in schedule order
  std::array<bool, kAdversaries> active = {true, true, true, true};  // --without
  bool mse_only = false;  // stop after pretraining; the pretrained generator is the final model
  bool resume = false;
};

// Each rank's share of a global batch of B over P ranks; throws saying so when B is not a
// multiple of P.
int batch_share(int B, int P);

// Everything the stages share.
struct TrainRun {
  // held_out: the generator's measure at the log steps (train/generator_measure.hpp); null: none.
  TrainRun(Context& ctx, const config::Config& config, data::DatasetCache cache, const std::string& run_dir,
           const TrainOptions& options, nn::Replicas* replicas = nullptr, const GeneratorMeasure* held_out = nullptr);

  Context& ctx;
  const config::Config& config;
  nn::Replicas* replicas;  // null: one process
  data::DatasetCache cache;
  int T, B;       // B: the global batch ([train] batch)
  int shard;      // this rank's share of it (B / ranks)
  int ranks() const { return replicas ? replicas->count() : 1; }
  int rank() const { return replicas ? replicas->index() : 0; }
  // Built (and checked non-empty) before the run folder exists, so a refused run leaves nothing.
  BatchList train_batches;
  RunDir dir;
  TrainOptions options;
  nn::Networks nets;
  Steps steps;
  BatchList classifier_batches, validation;
  // The generator's measure at every log step of the stages that train it (null: none).
  const GeneratorMeasure* held_out;
  // held_out's measures as a log field and a progress-line part (null and "" without one).
  nlohmann::json validate(nn::Generator& g, std::string& line);

  // The batch of step `step` of a stage drawn from `list` into the device: this rank's share.
  void load_batch(BatchOrder& order, const BatchList& list, long step, DeviceBatch& b, int classes);
  // Writes of the run folder: rank 0 writes (or removes), then every rank waits for it.
  void save(const std::string& path, const std::vector<nn::Network*>& networks, const nn::CheckpointInfo& info,
            const std::vector<nn::StateTensor>& extra = {});
  void remove(const std::string& path);
  // A number every rank must agree on (a validation score): the mean over the ranks.
  double agreed(double x);
  // Where the run comes from (train/provenance.hpp); every checkpoint records it. Null: not known.
  nlohmann::json provenance;
  // Checkpoint metadata with this run's config, normalisation and provenance.
  nn::CheckpointInfo info(const std::string& stage, long step) const;
  // Reads values(); throws naming the stage, step and loss when a listed slot is not finite,
  // or the stage, step, network and tensor when an optimizer of `optimizers` (with the name of
  // the network it trains) met a gradient that is not finite in this step (nn::Optimizer::
  // nonfinite_gradient). Either way the run stops before this step is saved.
  using WatchedOptimizers = std::vector<std::pair<nn::Optimizer*, std::string>>;
  std::vector<float> read_checked(const std::string& stage, long step,
                                  const std::vector<std::pair<int, std::string>>& watched,
                                  const WatchedOptimizers& optimizers);
  // Loads a stage's result into networks; a clear error when the stage has not run.
  void require(const std::string& stage, const std::vector<nn::Network*>& networks);
  // The resume checkpoint of `stage` when --resume and one exists: loads it and returns the
  // step to continue from (and its train_state), else 0.
  long resume_point(const std::string& stage, const std::vector<nn::Network*>& networks,
                    const std::vector<nn::StateTensor>& extra, nlohmann::json* state);
  void save_resume(const std::string& stage, long next_step, const std::vector<nn::Network*>& networks,
                   const std::vector<nn::StateTensor>& extra, const nlohmann::json& state);
  // The stage's result, recording the steps it ran; then its checkpoint and scratch files go.
  void finish_stage(const std::string& stage, const std::vector<nn::Network*>& networks, long steps);
  bool stage_done(const std::string& stage) const;  // its result file exists
};

// Whether any take of the dataset has phase annotations. Without them the classifier cannot be
// trained, so train leaves out the classifier and the phase discriminator, as --without phase.
bool has_phase_annotations(const data::DatasetCache& cache);

// Runs the selected stages in order, then writes model.safetensors when the generator is final.
// Without the phase discriminator (options.active), the classifier stage is left out too.
void run_schedule(TrainRun& run);

void run_classifier(TrainRun& run);
void run_pretrain(TrainRun& run);
void run_phase_pretrain(TrainRun& run);
void run_motion_pretrain(TrainRun& run);
void run_adversarial(TrainRun& run);

// The classifier's validation score (Table 2), in inference mode.
Confusion evaluate_classifier(TrainRun& run);

}  // namespace gesturecl::train
