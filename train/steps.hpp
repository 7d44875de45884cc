// The training steps of the paper's schedule, each one function that `gesturecl train`
// (train/schedule.hpp), the benchmarks and the PyTorch comparison all call. A step takes the
// networks, an optimizer, a batch on the device and an RNG key (the dropout masks), enqueues
// forward, backward and update, and writes its losses and accuracies into slots of a device
// buffer, values(); nothing is read back to the host (the caller reads values() when it logs or
// when a number must decide something, as the history rule of §6.1).
//
//   classifier_step      §4.2  per-frame softmax cross-entropy on the annotated frames
//   mse_step             §5.2  MSE (eq. 1) of the generator's motion against the real motion
//   discriminator_step   §6    one discriminator on real windows (target 1), then on generated
//                              ones (target 0), in separate batches, one update after each
//   generator_step       §7.1  eq. 3: the weighted mean of the active discriminators' BCE of the
//                              generated motion against target 1 (the phase path through the
//                              frozen classifier), one generator update
//   objective_step       §7.2  MSE + continuity (eq. 4) + fingers (eq. 5), one update
//
// The generated motion of discriminator_step and generator_step is the generator's output of
// the last generate() call, which runs the generator in training mode (its dropout) so that
// generator_step can back-propagate into it. The frozen classifier runs in inference mode and
// passes gradients through; its weights are never updated here. In generator_step the
// discriminators and the classifier are frozen (nn::FrozenParams): their backward passes
// compute the gradient of their input alone, not of their weights.
//
// Data-parallel training (train/distributed.hpp): with replicas, the batch is this replica's
// share of the global batch; every step averages its network's gradients over the replicas
// before its optimizer step, the continuity penalty pairs the windows of the global batch
// (across replicas' boundaries), the dropout keys carry the replica's index (each replica
// draws its own masks, as each sequence of one process does), and read_values() returns the
// means over the replicas (the global batch's losses and accuracies, the same on every replica).
#pragma once

#include <array>
#include <string>

#include "nn/networks/discriminator_inputs.hpp"
#include "nn/layers/loss.hpp"
#include "nn/networks/networks.hpp"
#include "nn/optim/optim.hpp"
#include "nn/ops/reduce.hpp"
#include "train/batches.hpp"
#include "config/config.hpp"

namespace gesturecl::train {

// The four discriminators of eq. 3, in the paper's order.
enum class Adversary { Phase = 0, Motion = 1, Minibatch = 2, Displacement = 3 };
constexpr int kAdversaries = 4;
const char* adversary_name(Adversary a);  // "phase", "motion", "minibatch", "displacement"

// eq. 3's weights w_p, w_r, w_m, w_d, each divided by their sum; a discriminator left out
// (--without) has weight 0 and the others renormalise, as eq. 3's denominator implies.
std::array<float, kAdversaries> adversarial_weights(const config::AdversarialConfig& c,
                                                    const std::array<bool, kAdversaries>& active);

// Slots of values().
enum Slot : int {
  kClassifierLoss = 0,
  kMseLoss,             // mse_step and the objective step's MSE
  kContinuityLoss,
  kFingerLoss,
  kDiscLossReal,        // + 2 * adversary: BCE on real, BCE on fake
  kDiscLossFake = kDiscLossReal + 1,
  kDiscAccReal = kDiscLossReal + 2 * kAdversaries,  // + 2 * adversary: accuracy real, fake
  kDiscAccFake = kDiscAccReal + 1,
  kGenLossPer = kDiscAccReal + 2 * kAdversaries,    // + adversary: BCE of the generated vs 1
                                                    // (eq. 3's loss: their weighted sum)
  kVelocityLoss = kGenLossPer + kAdversaries,       // the MSE of frame offsets (velocity_weight > 0)
  kSlots
};
inline int disc_slot(Slot base, Adversary a) { return base + 2 * int(a); }

class Steps {
 public:
  // norm: the dataset's normalisation (the finger penalty de-normalises by its deviations).
  Steps(Context& ctx, nn::Networks& nets, const config::Config& config, const data::Normalisation& norm,
        nn::Replicas* replicas = nullptr);

  // §4.2. class_weights (C) may be null.
  void classifier_step(nn::Optimizer& opt, const DeviceBatch& b, nn::RngKey key,
                       const Buffer<float>* class_weights);
  // §5.2, for any generator (the schedule's, or §6.2's fresh one).
  void mse_step(nn::Generator& g, nn::Optimizer& opt, const DeviceBatch& b, nn::RngKey key);

  // g forward in training mode on the batch's speech: the generated motion of the next steps.
  void generate(nn::Generator& g, const DeviceBatch& b, nn::RngKey key, bool train = true);
  const Buffer<float>& generated() const;

  // The input of a discriminator for motion y (T, B, 63) (the phase path through the frozen
  // classifier), written into a workspace and returned.
  const Buffer<float>& adversary_input(Adversary a, const Buffer<float>& y, const DeviceBatch& b);
  nn::Discriminator& discriminator(Adversary a);
  // The frozen classifier on motion y (T, B, 63) in inference mode: its probabilities (T, B, C).
  const Buffer<float>& classify(const Buffer<float>& y, const DeviceBatch& b);

  // One discriminator: real windows (target 1), then the last generated ones (target 0). With
  // update false its losses and accuracies are measured and nothing is updated.
  void discriminator_step(Adversary a, nn::Optimizer& opt, const DeviceBatch& b, nn::RngKey key,
                          bool update = true);
  // eq. 3 through the active discriminators (weight > 0), into generator g, one update.
  void generator_step(nn::Generator& g, nn::Optimizer& opt, const DeviceBatch& b,
                      const std::array<float, kAdversaries>& weights, nn::RngKey key);
  // §7.2: MSE + continuity + fingers with the config's weights, one update.
  void objective_step(nn::Generator& g, nn::Optimizer& opt, const DeviceBatch& b, nn::RngKey key);
  // One iteration of adversarial training (§7), as `gesturecl train` runs it and the
  // benchmarks time it: generate; each active discriminator's step (disc_opts[k], null for an
  // inactive one); the generator step on eq. 3; and, when step + 1 is a multiple of the
  // config's objective_every, the objective step (with objective_opt, or gen_opt when null).
  // A discriminator with held[k] set is measured but not updated this step (the ceiling of
  // [train.adversarial] discriminator_ceiling). Returns whether the objective step ran.
  bool adversarial_step(nn::Generator& g, nn::Optimizer& gen_opt,
                        const std::array<nn::Optimizer*, kAdversaries>& disc_opts, const DeviceBatch& b,
                        const std::array<float, kAdversaries>& weights, long step,
                        nn::Optimizer* objective_opt = nullptr,
                        const std::array<bool, kAdversaries>& held = {});

  // Losses and accuracies by Slot, on the device.
  const Buffer<float>& values() const { return values_; }
  std::vector<float> read_values();
  nn::Replicas* replicas() const { return replicas_; }

 private:
  // Gradients of params := their mean over the replicas (nothing without replicas).
  void average_gradients(const std::vector<nn::Param*>& params);
  // This replica's dropout key: the replica's index in the key's seed (bits 48 and up).
  nn::RngKey replica_key(nn::RngKey key) const;
  // eq. 4 over the global batch: the gathered motion of every replica in batch order.
  void continuity(const Buffer<float>& y, int T, int B, int J, float weight);

  Context& ctx_;
  nn::Networks& nets_;
  nn::Replicas* replicas_;
  const config::Config& config_;
  nn::Loss loss_;
  nn::Reduce reduce_;
  nn::GradTools grads_;
  nn::TensorOps ops_;
  nn::SequenceOps seq_;
  nn::DiscriminatorInputs inputs_;
  nn::Generator* last_generator_ = nullptr;
  Buffer<float> values_;
  Buffer<float> motion_std_;
  Buffer<int> finger_pairs_;
  Buffer<float> c_in_, dc_in_, dprob_, d_in_, dd_in_, dlogits_, dy_, dclass_;
  Buffer<float> scaled_fake_, scaled_real_, d_scaled_;
  Buffer<float> v_fake_, v_real_, dv_;  // frame offsets of the generated and real motion, the gradient
  // The velocity term: weight * MSE of the frame offsets of y against the batch's motion, its
  // gradient added to dy_ (nothing for a weight of 0).
  void velocity(const Buffer<float>& y, const DeviceBatch& b, int J, float weight);
  Buffer<float> y_gathered_, y_global_, dy_global_;  // with replicas: continuity's global batch
  std::vector<float> grad_host_;
};

}  // namespace gesturecl::train
