// Data-parallel training steps against one process (run by tests/mpi/run_mpi_test.sh under
// `mpirun -np 2`): the same global batch of 4 sequences, split 2 + 2 over the ranks, through
//   a classifier step (its cross-entropy skips unannotated frames and weights the classes: the
//     global normaliser; the classifier's batch norm),
//   an MSE pretraining step (the generator's batch norm),
//   two adversarial steps (the four discriminators on real and generated windows, the generator
//     on eq. 3 through all four, minibatch discrimination comparing across the ranks, and on the
//     second step the objective step, whose continuity penalty pairs windows across the ranks),
// with every dropout rate 0 (each rank draws its own masks, so with dropout the two runs differ
// by design; see train/steps.hpp). Every optimizer step is a plain SGD step applied by this
// test's optimizer, which records the gradients it is given: each gradient, every parameter
// after the steps, the batch-norm running statistics and the logged losses of the two ranks must
// match one process with the whole batch (rank 0 runs it after the data-parallel run) within
// |a - b| <= 2e-4 * max|b| + 1e-6 per tensor, and the two ranks' parameters must be the same bits.
// Exit 0: pass; 1: a mismatch; 2: not started by mpirun -np 2.
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "backend/context.hpp"
#include "backend/device.hpp"
#include "nn/networks/networks.hpp"
#include "train/batches.hpp"
#include "config/config.hpp"
#include "train/distributed.hpp"
#include "tests/recording_sgd.hpp"
#include "train/steps.hpp"

using namespace gesturecl;

namespace {

constexpr int kT = 20, kB = 4;

using Record = std::vector<std::pair<std::string, std::vector<float>>>;

// SGD applied on the host, recording each gradient it is given as "<tag> step <call> grad <param>".
testing::RecordingSgd recording_sgd(std::vector<nn::Param*> params, const std::string& tag, Record& record) {
  return testing::RecordingSgd(std::move(params), 0.05f,
                               [&record, tag](int call, const nn::Param& p, const std::vector<float>& g) {
                                 record.push_back({tag + " step " + std::to_string(call) + " grad " + p.name, g});
                               });
}

config::Config test_config() {
  config::Config c = config::default_config();
  config::NetworksConfig& n = c.networks;
  n.frames = kT;
  n.generator.dense = 24;  // 16 + a tail of 8 in batch norm's kernels
  n.generator.gru = 16;
  n.phase_classifier.dense = 8;
  n.phase_classifier.lstm = 8;
  n.phase_classifier.bilstm = 8;
  n.phase_discriminator.dense = 8;
  n.phase_discriminator.bilstm = 8;
  n.motion_discriminator.dense = 8;
  n.motion_discriminator.lstm = 8;
  n.displacement_discriminator.dense = 8;
  n.displacement_discriminator.lstm = 8;
  n.minibatch_discriminator.kernels = 6;
  n.minibatch_discriminator.dense = 8;
  n.minibatch_discriminator.hidden = 8;
  n.generator.dropout_pretrain = n.generator.dropout_adversarial = 0;
  n.generator.gru_dropout_pretrain = n.generator.gru_dropout_adversarial = n.generator.gru_recurrent_dropout = 0;
  n.phase_classifier.dropout = 0;
  for (auto* d : {&n.motion_discriminator, &n.displacement_discriminator}) {
    d->dropout = d->rnn_dropout = d->rnn_recurrent_dropout = 0;
  }
  n.phase_discriminator.dropout = n.phase_discriminator.rnn_dropout = n.phase_discriminator.rnn_recurrent_dropout = 0;
  n.minibatch_discriminator.dropout = 0;
  c.train.batch = kB;
  return c;
}

// A global batch (T, B, ...) of random normalised features; about a third of the frames unannotated.
data::Batch global_batch(int classes) {
  std::mt19937 rng(11);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  data::Batch b;
  b.T = kT;
  b.B = kB;
  for (int i = 0; i < kT * kB * 27; ++i) b.speech.push_back(normal(rng));
  for (int i = 0; i < kT * kB * 63; ++i) b.motion.push_back(normal(rng));
  for (int i = 0; i < kT * kB; ++i) {
    const bool unannotated = rng() % 3 == 0;
    const int label = int(rng() % unsigned(classes));
    b.labels.push_back(unannotated ? -1 : label);
  }
  return b;
}

// Sequences [first, first + n) of a time-major batch.
data::Batch share(const data::Batch& g, int first, int n) {
  data::Batch s;
  s.T = g.T;
  s.B = n;
  for (int t = 0; t < g.T; ++t) {
    for (int b = first; b < first + n; ++b) {
      const size_t row = size_t(t) * g.B + b;
      s.speech.insert(s.speech.end(), g.speech.begin() + long(row * 27), g.speech.begin() + long((row + 1) * 27));
      s.motion.insert(s.motion.end(), g.motion.begin() + long(row * 63), g.motion.begin() + long((row + 1) * 63));
      s.labels.push_back(g.labels[row]);
    }
  }
  return s;
}

// The whole sequence of steps; returns the recorded gradients, then the losses of each step,
// then every parameter and state tensor.
Record run_steps(Context& ctx, const config::Config& config, const data::Batch& host, nn::Replicas* replicas) {
  nn::Networks nets(ctx, config.networks);
  nets.init(config.seed);
  nets.set_replicas(replicas);
  data::Normalisation norm;
  train::Steps steps(ctx, nets, config, norm, replicas);
  train::DeviceBatch b(ctx);
  b.upload(ctx, host);
  Record rec;
  const auto values = [&](const std::string& tag) { rec.push_back({"values after " + tag, steps.read_values()}); };

  const int C = nets.phase_classifier.classes();
  std::vector<float> w(static_cast<size_t>(C), 0.0f);
  for (int k = 0; k < C; ++k) w[size_t(k)] = 0.5f + 0.25f * float(k);
  Buffer<float> class_weights(ctx, w);
  auto copt = recording_sgd(nets.phase_classifier.params(), "classifier", rec);
  steps.classifier_step(copt, b, {config.seed, 0, 100000u}, &class_weights);
  values("classifier step");

  auto popt = recording_sgd(nets.generator.params(), "pretrain", rec);
  steps.mse_step(nets.generator, popt, b, {config.seed, 0, 200000u});
  values("MSE step");

  nets.generator.set_stage(true);
  auto gopt = recording_sgd(nets.generator.params(), "generator", rec);
  std::vector<std::unique_ptr<testing::RecordingSgd>> dopt;
  std::array<nn::Optimizer*, train::kAdversaries> disc{};
  for (int k = 0; k < train::kAdversaries; ++k) {
    nn::Discriminator& d = steps.discriminator(train::Adversary(k));
    dopt.push_back(std::make_unique<testing::RecordingSgd>(recording_sgd(d.params(), d.name(), rec)));
    disc[size_t(k)] = dopt.back().get();
  }
  const auto weights = train::adversarial_weights(config.train.adversarial, {true, true, true, true});
  for (long s = 0; s < 2; ++s) {
    steps.adversarial_step(nets.generator, gopt, disc, b, weights, s);
    values("adversarial step " + std::to_string(s));
  }
  for (nn::Network* n : nets.all()) {
    for (nn::Param* p : n->params()) rec.push_back({"value " + p->name, p->value.download()});
    for (const nn::StateTensor& t : n->state()) rec.push_back({"state " + t.name, t.buffer->download()});
  }
  return rec;
}

bool close(const std::string& name, const std::vector<float>& got, const std::vector<float>& want) {
  if (got.size() != want.size()) {
    std::cerr << "FAIL " << name << ": " << got.size() << " values, one process " << want.size() << "\n";
    return false;
  }
  float scale = 0, worst = 0;
  size_t at = 0;
  for (size_t i = 0; i < want.size(); ++i) scale = std::max(scale, std::fabs(want[i]));
  for (size_t i = 0; i < want.size(); ++i) {
    const float d = std::fabs(got[i] - want[i]);
    if (!(d <= worst)) { worst = d; at = i; }
  }
  const float tol = 2e-4f * scale + 1e-6f;
  if (!(worst <= tol)) {
    std::cerr << "FAIL " << name << "[" << at << "]: 2 ranks " << got[at] << ", one process " << want[at]
              << " (|diff| " << worst << " > " << tol << ")\n";
    return false;
  }
  return true;
}

}  // namespace

int main() {
  try {
    train::Distributed dist;
    if (dist.world().size != 2) {
      std::cerr << "data_parallel_test: run it with mpirun -np 2 (this world has " << dist.world().size << " rank)\n";
      return 2;
    }
    const int rank = dist.world().rank;
    Context ctx(select_device_from_env());
    const config::Config config = test_config();
    const data::Batch whole = global_batch(config.networks.phase_classifier.classes);
    const Record mine = run_steps(ctx, config, share(whole, rank * kB / 2, kB / 2), dist.replicas());

    // Both ranks hold the same bits of every parameter.
    std::vector<float> flat, both;
    for (const auto& [name, v] : mine)
      if (name.rfind("value ", 0) == 0 || name.rfind("state ", 0) == 0) flat.insert(flat.end(), v.begin(), v.end());
    dist.replicas()->gather(flat, both);
    int failures = 0;
    if (std::memcmp(both.data(), both.data() + flat.size(), flat.size() * sizeof(float)) != 0) {
      std::cerr << "FAIL: the two ranks' parameters differ after the steps\n";
      ++failures;
    }
    if (rank == 0) {
      const Record one = run_steps(ctx, config, whole, nullptr);
      if (one.size() != mine.size()) {
        std::cerr << "FAIL: " << mine.size() << " records, one process " << one.size() << "\n";
        return 1;
      }
      for (size_t i = 0; i < one.size(); ++i) {
        if (one[i].first != mine[i].first) {
          std::cerr << "FAIL: record " << i << " is " << mine[i].first << ", one process " << one[i].first << "\n";
          return 1;
        }
        if (!close(one[i].first, mine[i].second, one[i].second)) ++failures;
      }
      std::cout << "data_parallel_test: " << one.size() << " tensors (gradients of every optimizer step, losses, "
                << "parameters, batch-norm statistics) of 2 ranks against one process: " << failures
                << " mismatches\n";
    }
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "data_parallel_test: " << e.what() << "\n";
    return 1;
  }
}
