#include "train/steps.hpp"

#include "backend/error.hpp"

namespace gesturecl::train {

namespace {
constexpr int kJointValues = 63;

// Dropout keys of the uses within one step: the networks add their own site bases (< 1000) to
// key.tensor, so uses 1000 apart never share a mask.
nn::RngKey use(nn::RngKey key, std::uint32_t k) { return {key.seed, key.step, key.tensor + 1000u * k}; }

std::vector<int> arm_columns(const config::Config& c) {
  std::vector<int> cols;
  for (int j : c.skeleton.arm_joints)
    for (int k = 0; k < 3; ++k) cols.push_back(3 * j + k);
  return cols;
}
}  // namespace

const char* adversary_name(Adversary a) {
  switch (a) {
    case Adversary::Phase: return "phase";
    case Adversary::Motion: return "motion";
    case Adversary::Minibatch: return "minibatch";
    case Adversary::Displacement: return "displacement";
  }
  return "?";
}

std::array<float, kAdversaries> adversarial_weights(const config::AdversarialConfig& c,
                                                    const std::array<bool, kAdversaries>& active) {
  const std::array<float, kAdversaries> w = {c.weight_phase, c.weight_motion, c.weight_minibatch,
                                             c.weight_displacement};
  float sum = 0;
  for (int a = 0; a < kAdversaries; ++a) sum += active[size_t(a)] ? w[size_t(a)] : 0.0f;
  if (!(sum > 0)) throw std::invalid_argument("eq. 3: no discriminator with a weight above 0 is left");
  std::array<float, kAdversaries> out{};
  for (int a = 0; a < kAdversaries; ++a) out[size_t(a)] = active[size_t(a)] ? w[size_t(a)] / sum : 0.0f;
  return out;
}

Steps::Steps(Context& ctx, nn::Networks& nets, const config::Config& config, const data::Normalisation& norm,
             nn::Replicas* replicas)
    : ctx_(ctx),
      nets_(nets),
      replicas_(replicas),
      config_(config),
      loss_(ctx),
      reduce_(ctx),
      grads_(ctx),
      ops_(ctx),
      seq_(ctx),
      inputs_(ctx, arm_columns(config), 3 * config.networks.generator.joints,
              config.networks.generator.speech_features, config.networks.phase_classifier.pitch),
      values_(ctx, size_t(kSlots)),
      motion_std_(ctx, norm.motion_std.empty() ? std::vector<float>(kJointValues, 1.0f) : norm.motion_std),
      finger_pairs_(ctx, config.skeleton.finger_pairs),
      c_in_(ctx, 1), dc_in_(ctx, 1), dprob_(ctx, 1), d_in_(ctx, 1), dd_in_(ctx, 1), dlogits_(ctx, 1), dy_(ctx, 1),
      dclass_(ctx, 1), scaled_fake_(ctx, 1), scaled_real_(ctx, 1), d_scaled_(ctx, 1), v_fake_(ctx, 1), v_real_(ctx, 1),
      dv_(ctx, 1), y_gathered_(ctx, 1),
      y_global_(ctx, 1), dy_global_(ctx, 1) {
  loss_.set_replicas(replicas_);
  if (motion_std_.size() != size_t(kJointValues)) {
    throw BackendError("training: the normalisation has " + std::to_string(norm.motion_std.size()) +
                       " motion deviations, the model 63");
  }
}

std::vector<float> Steps::read_values() {
  std::vector<float> v = values_.download();
  if (nn::distributed(replicas_)) replicas_->sum(v, 1.0f / static_cast<float>(replicas_->count()));
  return v;
}

void Steps::average_gradients(const std::vector<nn::Param*>& params) {
  if (!nn::distributed(replicas_)) return;
  // One vector for the whole network: one sum over the replicas per optimizer step.
  size_t n = 0;
  for (const nn::Param* p : params) n += p->grad.size();
  grad_host_.resize(n);
  size_t at = 0;
  for (const nn::Param* p : params) {
    p->grad.download(grad_host_.data() + at, p->grad.size());
    at += p->grad.size();
  }
  replicas_->sum(grad_host_, 1.0f / static_cast<float>(replicas_->count()));
  at = 0;
  for (nn::Param* p : params) {
    p->grad.upload(grad_host_.data() + at, p->grad.size());
    at += p->grad.size();
  }
}

nn::RngKey Steps::replica_key(nn::RngKey key) const {
  if (nn::distributed(replicas_)) key.seed ^= std::uint64_t(replicas_->index()) << 48;
  return key;
}

void Steps::continuity(const Buffer<float>& y, int T, int B, int J, float weight) {
  if (!nn::distributed(replicas_)) {
    loss_.continuity(values_, kContinuityLoss, dy_, y, T, B, J, {weight, true});
    return;
  }
  // The pairs (window b's last frame, window b+1's first) of the global batch: a replica's
  // first window pairs with the previous replica's last. Every replica gathers every share of
  // y (T, B, J) and lays them out as the global (T, P*B, J); the penalty's value is then the
  // global one, and this replica keeps the gradient of its own columns, times P (the convention
  // of nn/replicas.hpp: the steps divide every gradient by P when they average).
  const int P = replicas_->count(), r = replicas_->index(), BJ = B * J, n = T * BJ;
  nn::ensure_size(ctx_, y_gathered_, size_t(P) * n);
  nn::ensure_size(ctx_, y_global_, size_t(P) * n);
  nn::ensure_size(ctx_, dy_global_, size_t(P) * n);
  replicas_->gather(y, size_t(n), y_gathered_);
  for (int q = 0; q < P; ++q) ops_.copy_block(y_global_, q * BJ, P * BJ, y_gathered_, q * n, BJ, T, BJ);
  loss_.continuity(values_, kContinuityLoss, dy_global_, y_global_, T, P * B, J, {weight * float(P), false});
  ops_.copy_block(dy_, 0, BJ, dy_global_, r * BJ, P * BJ, T, BJ, true);
}

void Steps::velocity(const Buffer<float>& y, const DeviceBatch& b, int J, float weight) {
  if (!(weight > 0)) return;
  const int BJ = b.B * J, n = b.T * BJ;
  for (Buffer<float>* buf : {&v_fake_, &v_real_, &dv_}) nn::ensure_size(ctx_, *buf, size_t(n));
  seq_.frame_offsets(v_fake_, y, b.T, BJ);
  seq_.frame_offsets(v_real_, b.motion, b.T, BJ);
  loss_.mse(values_, kVelocityLoss, dv_, v_fake_, v_real_, n, {weight, false});
  seq_.frame_offsets_backward(dy_, dv_, b.T, BJ, true);
}

void Steps::classifier_step(nn::Optimizer& opt, const DeviceBatch& b, nn::RngKey key,
                            const Buffer<float>* class_weights) {
  nn::PhaseClassifier& cls = nets_.phase_classifier;
  const int R = b.T * b.B, C = cls.classes();
  grads_.zero(cls.params());
  nn::ensure_size(ctx_, c_in_, size_t(R) * cls.input_features());
  nn::ensure_size(ctx_, dclass_, size_t(R) * C);
  inputs_.classifier(c_in_, b.motion, b.speech, b.T, b.B);
  cls.forward(c_in_, b.T, b.B, true, replica_key(key));
  loss_.softmax_xent(values_, kClassifierLoss, dclass_, cls.logits(), b.labels, R, C, class_weights);
  cls.backward_logits(dclass_, nullptr);
  average_gradients(cls.params());
  opt.step();
}

void Steps::mse_step(nn::Generator& g, nn::Optimizer& opt, const DeviceBatch& b, nn::RngKey key) {
  const int n = b.T * b.B * g.output_features();
  grads_.zero(g.params());
  nn::ensure_size(ctx_, dy_, size_t(n));
  g.forward(b.generator_input(), b.T, b.B, true, replica_key(key), b.P);
  loss_.mse(values_, kMseLoss, dy_, g.output(), b.motion, n);
  velocity(g.output(), b, g.output_features(), config_.train.pretrain.velocity_weight);
  g.backward(dy_, nullptr);
  average_gradients(g.params());
  opt.step();
}

void Steps::generate(nn::Generator& g, const DeviceBatch& b, nn::RngKey key, bool train) {
  g.forward(b.generator_input(), b.T, b.B, train, replica_key(key), b.P);
  last_generator_ = &g;
}

const Buffer<float>& Steps::generated() const {
  if (last_generator_ == nullptr) throw BackendError("training: a discriminator step before generate()");
  return last_generator_->output();
}

nn::Discriminator& Steps::discriminator(Adversary a) {
  switch (a) {
    case Adversary::Phase: return nets_.phase_discriminator;
    case Adversary::Motion: return nets_.motion_discriminator;
    case Adversary::Minibatch: return nets_.minibatch_discriminator;
    case Adversary::Displacement: return nets_.displacement_discriminator;
  }
  throw BackendError("training: unknown discriminator");
}

const Buffer<float>& Steps::adversary_input(Adversary a, const Buffer<float>& y, const DeviceBatch& b) {
  const int R = b.T * b.B;
  if (a == Adversary::Minibatch) return y;
  nn::ensure_size(ctx_, d_in_, size_t(R) * discriminator(a).input_features());
  if (a == Adversary::Motion) {
    inputs_.motion(d_in_, y, b.speech, b.T, b.B);
  } else if (a == Adversary::Displacement) {
    inputs_.displacement(d_in_, y, b.T, b.B);
  } else {
    nn::PhaseClassifier& cls = nets_.phase_classifier;
    inputs_.phase(d_in_, classify(y, b), cls.classes(), b.speech, b.T, b.B);
  }
  return d_in_;
}

const Buffer<float>& Steps::classify(const Buffer<float>& y, const DeviceBatch& b) {
  nn::PhaseClassifier& cls = nets_.phase_classifier;
  nn::ensure_size(ctx_, c_in_, size_t(b.T) * b.B * cls.input_features());
  inputs_.classifier(c_in_, y, b.speech, b.T, b.B);
  cls.forward(c_in_, b.T, b.B, false);  // frozen: inference mode
  return cls.probabilities();
}

void Steps::discriminator_step(Adversary a, nn::Optimizer& opt, const DeviceBatch& b, nn::RngKey key,
                               bool update) {
  nn::Discriminator& d = discriminator(a);
  nn::ensure_size(ctx_, dlogits_, size_t(b.B));
  // Real windows, target 1; then generated ones, target 0: separate batches, one update each.
  for (int fake = 0; fake < 2; ++fake) {
    grads_.zero(d.params());
    const Buffer<float>& x = adversary_input(a, fake ? generated() : b.motion, b);
    d.forward(x, b.T, b.B, true, replica_key(use(key, 1 + fake)));
    const float target = fake ? 0.0f : 1.0f;
    loss_.bce_logits(values_, disc_slot(kDiscLossReal, a) + fake, dlogits_, d.logits(), b.B, target);
    reduce_.binary_accuracy(values_, disc_slot(kDiscAccReal, a) + fake, d.logits(), b.B, target);
    if (!update) continue;
    d.backward(dlogits_, nullptr);
    average_gradients(d.params());
    opt.step();
  }
}

void Steps::generator_step(nn::Generator& g, nn::Optimizer& opt, const DeviceBatch& b,
                           const std::array<float, kAdversaries>& weights, nn::RngKey key) {
  if (last_generator_ != &g) throw BackendError("training: generator_step without generate() of that generator");
  const int R = b.T * b.B, J = g.output_features();
  nn::PhaseClassifier& cls = nets_.phase_classifier;
  grads_.zero(g.params());
  nn::ensure_size(ctx_, dy_, size_t(R) * J);
  nn::ensure_size(ctx_, dlogits_, size_t(b.B));
  ops_.fill(dy_, R * J, 0.0f);
  const Buffer<float>& y = g.output();
  // The discriminators and the classifier only pass gradients to the generator here: frozen, so
  // their backward passes compute dx alone, as PyTorch's requires_grad_(False) (the twin does).
  const nn::FrozenParams frozen_classifier(cls.params());
  for (int k = 0; k < kAdversaries; ++k) {
    const float w = weights[size_t(k)];
    if (w <= 0) continue;
    const Adversary a = static_cast<Adversary>(k);
    nn::Discriminator& d = discriminator(a);
    const nn::FrozenParams frozen(d.params());
    const Buffer<float>& x = adversary_input(a, y, b);
    d.forward(x, b.T, b.B, true, replica_key(use(key, 3 + k)));
    // The generator wants each discriminator to say "real": BCE against 1, weighted by eq. 3.
    loss_.bce_logits(values_, kGenLossPer + k, dlogits_, d.logits(), b.B, 1.0f, nullptr, {w, false});
    if (a == Adversary::Minibatch) {
      d.backward(dlogits_, &dy_, true);
      continue;
    }
    nn::ensure_size(ctx_, dd_in_, size_t(R) * d.input_features());
    d.backward(dlogits_, &dd_in_);
    if (a == Adversary::Motion) {
      inputs_.motion_backward(dy_, dd_in_, b.T, b.B);
    } else if (a == Adversary::Displacement) {
      inputs_.displacement_backward(dy_, dd_in_, b.T, b.B);
    } else {
      nn::ensure_size(ctx_, dprob_, size_t(R) * cls.classes());
      nn::ensure_size(ctx_, dc_in_, size_t(R) * cls.input_features());
      inputs_.phase_backward(dprob_, dd_in_, cls.classes(), b.T, b.B);
      cls.backward_probabilities(dprob_, &dc_in_);
      inputs_.classifier_backward(dy_, dc_in_, b.T, b.B);
    }
  }
  g.backward(dy_, nullptr);
  average_gradients(g.params());
  opt.step();
}

void Steps::objective_step(nn::Generator& g, nn::Optimizer& opt, const DeviceBatch& b, nn::RngKey key) {
  const config::AdversarialConfig& c = config_.train.adversarial;
  const int R = b.T * b.B, J = g.output_features(), n = R * J;
  const int P = static_cast<int>(config_.skeleton.finger_pairs.size() / 2);
  grads_.zero(g.params());
  for (Buffer<float>* buf : {&dy_, &scaled_fake_, &scaled_real_, &d_scaled_}) nn::ensure_size(ctx_, *buf, size_t(n));
  g.forward(b.generator_input(), b.T, b.B, true, replica_key(key), b.P);
  const Buffer<float>& y = g.output();
  loss_.mse(values_, kMseLoss, dy_, y, b.motion, n, {c.mse_weight, false});
  velocity(y, b, J, c.velocity_weight);
  continuity(y, b.T, b.B, J, c.continuity_weight);
  // eq. 5 on positions in the skeleton's units: x * deviation (the means cancel in the
  // fingertip-minus-wrist offsets), and the gradient back through the same scaling.
  seq_.scale_columns(scaled_fake_, y, motion_std_, R, J);
  seq_.scale_columns(scaled_real_, b.motion, motion_std_, R, J);
  loss_.finger(values_, kFingerLoss, d_scaled_, scaled_fake_, scaled_real_, R, J, finger_pairs_, P,
               {c.finger_weight, false});
  seq_.scale_columns(dy_, d_scaled_, motion_std_, R, J, true);
  g.backward(dy_, nullptr);
  average_gradients(g.params());
  opt.step();
  last_generator_ = &g;
}

bool Steps::adversarial_step(nn::Generator& g, nn::Optimizer& gen_opt,
                             const std::array<nn::Optimizer*, kAdversaries>& disc_opts, const DeviceBatch& b,
                             const std::array<float, kAdversaries>& weights, long step, nn::Optimizer* objective_opt,
                             const std::array<bool, kAdversaries>& held) {
  const nn::RngKey key{config_.seed, std::uint32_t(step), 500000u};
  generate(g, b, key);
  for (int k = 0; k < kAdversaries; ++k)
    if (disc_opts[size_t(k)] != nullptr) discriminator_step(Adversary(k), *disc_opts[size_t(k)], b, key, !held[size_t(k)]);
  generator_step(g, gen_opt, b, weights, key);
  const bool objective = (step + 1) % config_.train.adversarial.objective_every == 0;
  if (objective) {
    objective_step(g, objective_opt ? *objective_opt : gen_opt, b, {config_.seed, std::uint32_t(step), 550000u});
  }
  return objective;
}

}  // namespace gesturecl::train
