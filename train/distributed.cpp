#include "train/distributed.hpp"

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

#ifdef GESTURECL_HAVE_MPI
#include <mpi.h>
#endif

namespace gesturecl::train {

bool mpi_available() {
#ifdef GESTURECL_HAVE_MPI
  return true;
#else
  return false;
#endif
}

std::string mpi_launcher_variable() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
    if (const char* v = std::getenv(name)) return std::string(name) + "=" + v;
  }
  return "";
}

#ifdef GESTURECL_HAVE_MPI
namespace {

void mpi_check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw std::runtime_error(std::string(what) + ": " + std::string(text, size_t(len)));
}

// Seconds since t0 into total.
struct Timed {
  explicit Timed(double& total) : total_(total), t0_(std::chrono::steady_clock::now()) {}
  ~Timed() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  double& total_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

class MpiReplicas : public nn::Replicas {
 public:
  MpiReplicas(int rank, int size) : rank_(rank), size_(size) {}
  Traffic traffic;
  int count() const override { return size_; }
  int index() const override { return rank_; }

  // Ring reduce-scatter, then ring all-gather (see train/distributed.hpp).
  void sum(std::vector<float>& x, float scale) override {
    Timed timed(traffic.seconds);
    const int P = size_, r = rank_;
    const size_t n = x.size();
    traffic.calls += 1;
    std::vector<size_t> at(size_t(P) + 1);
    for (int c = 0; c <= P; ++c) at[size_t(c)] = n * size_t(c) / size_t(P);
    const auto len = [&](int c) { return int(at[size_t(c) + 1] - at[size_t(c)]); };
    const int next = (r + 1) % P, prev = (r + P - 1) % P;
    std::vector<float> in(n / size_t(P) + 1);
    // Step s: send chunk (r - s), receive chunk (r - s - 1) and add it in: after P - 1 steps
    // this rank holds the whole sum of chunk r + 1, accumulated as c, c+1, ..., c-1.
    for (int s = 0; s < P - 1; ++s) {
      const int send = ((r - s) % P + P) % P, recv = ((r - s - 1) % P + P) % P;
      traffic.bytes_sent += std::uint64_t(len(send)) * sizeof(float);
      mpi_check(MPI_Sendrecv(x.data() + at[size_t(send)], len(send), MPI_FLOAT, next, 100 + s, in.data(), len(recv),
                             MPI_FLOAT, prev, 100 + s, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
                "MPI_Sendrecv (sum over ranks)");
      float* dst = x.data() + at[size_t(recv)];
      for (int i = 0; i < len(recv); ++i) dst[i] = in[size_t(i)] + dst[i];
    }
    const int own = (r + 1) % P;
    if (scale != 1.0f) {
      float* dst = x.data() + at[size_t(own)];
      for (int i = 0; i < len(own); ++i) dst[i] *= scale;
    }
    // All-gather: step s sends chunk (r + 1 - s), receives chunk (r - s), as they are.
    for (int s = 0; s < P - 1; ++s) {
      const int send = ((r + 1 - s) % P + P) % P, recv = ((r - s) % P + P) % P;
      traffic.bytes_sent += std::uint64_t(len(send)) * sizeof(float);
      mpi_check(MPI_Sendrecv(x.data() + at[size_t(send)], len(send), MPI_FLOAT, next, 200 + s,
                             x.data() + at[size_t(recv)], len(recv), MPI_FLOAT, prev, 200 + s, MPI_COMM_WORLD,
                             MPI_STATUS_IGNORE),
                "MPI_Sendrecv (sum over ranks)");
    }
  }

  void gather(const std::vector<float>& local, std::vector<float>& all) override {
    Timed timed(traffic.seconds);
    traffic.calls += 1;
    traffic.bytes_sent += std::uint64_t(local.size()) * sizeof(float) * std::uint64_t(size_ - 1);
    all.resize(local.size() * size_t(size_));
    mpi_check(MPI_Allgather(local.data(), int(local.size()), MPI_FLOAT, all.data(), int(local.size()), MPI_FLOAT,
                            MPI_COMM_WORLD),
              "MPI_Allgather");
  }

  void barrier() override {
    Timed timed(traffic.seconds);
    traffic.calls += 1;
    mpi_check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
  }

 private:
  int rank_, size_;
};
#endif

Traffic Distributed::traffic() const {
#ifdef GESTURECL_HAVE_MPI
  if (replicas_) return static_cast<const MpiReplicas&>(*replicas_).traffic;
#endif
  return {};
}

std::string Traffic::describe() const {
  std::ostringstream o;
  o.precision(3);
  o << calls << " exchanges between the ranks, " << double(bytes_sent) / 1e6 << " MB sent by this rank, "
    << seconds << " s in them (waits for the other ranks included)";
  return o.str();
}

Distributed::Distributed() {
  const std::string launcher = mpi_launcher_variable();
  if (launcher.empty()) return;
#ifdef GESTURECL_HAVE_MPI
  int provided = 0;
  mpi_check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  started_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &world_.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &world_.size);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, world_.rank, MPI_INFO_NULL, &local);
  MPI_Comm_rank(local, &world_.local_rank);
  MPI_Comm_size(local, &world_.local_size);
  MPI_Comm_free(&local);
  if (world_.size > 1) replicas_ = std::make_unique<MpiReplicas>(world_.rank, world_.size);
#else
  throw std::runtime_error("started by an MPI launcher (" + launcher +
                           ") but this build of gesturecl has no MPI: every process would train alone and write "
                           "the same run folder; install libopenmpi-dev (scripts/install-deps.sh does) and rebuild, "
                           "or run gesturecl train without mpirun");
#endif
}

Distributed::~Distributed() {
#ifdef GESTURECL_HAVE_MPI
  replicas_.reset();
  if (started_) MPI_Finalize();
#endif
}

void Distributed::abort(int code) {
#ifdef GESTURECL_HAVE_MPI
  if (started_) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace gesturecl::train
