// Data-parallel training over MPI: `mpirun -np N gesturecl train CACHE -o RUN_DIR ...`.
//
// Each of the N processes (ranks) runs the whole schedule on its own OpenCL device with 1/N of
// every global batch (rank r: sequences r*B/N .. (r+1)*B/N - 1 of each batch of B); gradients
// are averaged over the ranks before every optimizer step of every network, so every rank holds
// the same weights at every step. What depends on the whole batch is computed over the global
// batch (nn/replicas.hpp): batch norm's statistics, minibatch discrimination's comparisons, the
// continuity penalty's neighbouring windows across ranks, the classifier's cross-entropy
// normaliser, and the logged losses and accuracies (so §6.1's rule sees global accuracies and
// every rank decides alike). Rank 0 alone writes the run folder and prints.
//
// MPI is started only when an MPI launcher started this process (OpenMPI's OMPI_COMM_WORLD_SIZE,
// PMI_SIZE of MPICH's Hydra, or PMIX_RANK in the environment); a plain `gesturecl train` never
// touches MPI. A build without MPI (CMake found none) refuses to run under a launcher, naming the
// variable it saw, rather than let N processes write the same folder.
//
// Sums over ranks are a ring reduce-scatter and all-gather of MPI_Sendrecv messages: chunk c of
// a vector is summed in the order c, c+1, ..., c-1 (mod N), fixed by the ranks, never by
// arrival, so two runs with the same N compute the same bits; all ranks end with the same bits.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "nn/replicas.hpp"

namespace gesturecl::train {

// What this rank's sums, gathers and barriers cost so far.
struct Traffic {
  long calls = 0;
  std::uint64_t bytes_sent = 0;
  double seconds = 0;  // wall time inside them, waits for slower ranks included
  std::string describe() const;
};

struct World {
  int rank = 0, size = 1;              // in the job
  int local_rank = 0, local_size = 1;  // on this machine (MPI_COMM_TYPE_SHARED)
};

// Whether this build has MPI (CMake's FindMPI found it).
bool mpi_available();
// The launcher's variable ("OMPI_COMM_WORLD_SIZE=2"), or "" when no MPI launcher started us.
std::string mpi_launcher_variable();

class Distributed {
 public:
  // Starts MPI when launched by an MPI launcher (see above), else a world of one. Throws when
  // launched by one and this build has no MPI.
  Distributed();
  ~Distributed();  // MPI_Finalize
  Distributed(const Distributed&) = delete;
  Distributed& operator=(const Distributed&) = delete;

  const World& world() const { return world_; }
  bool active() const { return world_.size > 1; }
  // The ranks as replicas for the layers and steps; null for a world of one.
  nn::Replicas* replicas() { return replicas_.get(); }
  Traffic traffic() const;
  // Ends every rank of the job with `code` (MPI_Abort): a rank that fails stops the others,
  // which would otherwise wait in their next sum for ever.
  [[noreturn]] void abort(int code);

 private:
  World world_;
  bool started_ = false;
  std::unique_ptr<nn::Replicas> replicas_;
};

}  // namespace gesturecl::train
