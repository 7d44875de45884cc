// Data parallelism as the layers see it: `count()` replicas of the same networks, each with an
// equal share of every global batch (replica r holds sequences r*n .. r*n + n - 1 of a batch of
// count()*n). A layer whose result depends on the whole batch asks the other replicas for their
// numbers through this interface:
//   - batch norm's training statistics are over the global batch (BatchNorm::set_replicas);
//   - minibatch discrimination compares each sample with every sample of the global batch
//     (MinibatchDiscrimination::set_replicas);
//   - the training steps average every gradient before every optimizer step, and the losses
//     and accuracies they log (train/steps.hpp).
// The MPI implementation is train/distributed.hpp; one process has no Replicas (a null pointer),
// and every layer then runs exactly as before.
//
// Every call is collective: every replica makes the same calls in the same order. Results are
// the same bits on every replica, and the same bits on every run with the same count(): the
// order of every sum is fixed by the replica indices, never by arrival.
#pragma once

#include <cstddef>
#include <vector>

#include "backend/buffer.hpp"

namespace gesturecl::nn {

class Replicas {
 public:
  virtual ~Replicas() = default;
  virtual int count() const = 0;
  virtual int index() const = 0;

  // x[0 .. n) := scale * (the sum over replicas of x[0 .. n)), on the host.
  virtual void sum(std::vector<float>& x, float scale = 1.0f) = 0;
  // all[r*n .. (r+1)*n) := replica r's local[0 .. n), on the host; all is resized.
  virtual void gather(const std::vector<float>& local, std::vector<float>& all) = 0;
  // Returns when every replica has called it (e.g. after replica 0 wrote a file the others read).
  virtual void barrier() = 0;

  // The same on device buffers: downloaded, combined, uploaded (a host wait each).
  void sum(Buffer<float>& x, std::size_t n, float scale = 1.0f) {
    std::vector<float> h(n);
    x.download(h.data(), n);
    sum(h, scale);
    x.upload(h.data(), n);
  }
  // all (count()*n) from each replica's local[0 .. n).
  void gather(const Buffer<float>& local, std::size_t n, Buffer<float>& all) {
    std::vector<float> h(n), out;
    local.download(h.data(), n);
    gather(h, out);
    all.upload(out.data(), out.size());
  }
};

// Whether r is set and has more than one replica.
inline bool distributed(const Replicas* r) { return r != nullptr && r->count() > 1; }

}  // namespace gesturecl::nn
