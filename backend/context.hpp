// One OpenCL device in use: its context, an in-order queue with profiling on, and the cache of
// built programs.
//
// Program cache: key = (kernel files, extra options). A program is built once per Context, and
// the application makes one Context per device and process, so each program is built once per
// process and device. The cache is guarded by a mutex. PoCL keeps compiled binaries on disk
// itself (POCL_CACHE_DIR), so we never read CL_PROGRAM_BINARIES (that forces a second compile).
//
// Every build gets the options of build_options(): OpenCL C 1.2, and -D flags from the device
// (GESTURECL_HAS_FP64, GESTURECL_DEVICE_CPU / _GPU) so that kernels can choose variants without
// assuming anything.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "backend/device.hpp"
#include "backend/opencl.hpp"
#include "backend/profiling.hpp"
#include "backend/program_cache.hpp"
#include "backend/tuning.hpp"

namespace gesturecl {

class Context {
 public:
  // tuning: the parameters the layers' kernels are built with where they differ from the
  // device's defaults (backend/tuning.hpp); empty, every parameter takes its default. The
  // commands pass the device's tuning file (tune/tuning_file.hpp), the tests nothing.
  explicit Context(DeviceInfo device, Tuning tuning = {});
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const DeviceInfo& device() const { return device_; }
  const cl::Context& cl_context() const { return context_; }
  const cl::CommandQueue& queue() const { return queue_; }

  // The device-derived options every program is built with.
  const std::string& build_options() const { return base_options_; }

  // The tuning this context was made with (backend/tuning.hpp): source names its file, or is
  // empty where every parameter has its default.
  const Tuning& tuning() const { return tuning_; }

  // The register tiles of the GEMM's CPU shape and of the fused recurrent steps: true, one pass
  // over a tile of 8 rows x 32 columns, whose 16 float16 accumulators take 16 of the 32
  // registers where a SIMD register holds 16 floats (AVX-512); false, passes of 16 columns whose
  // accumulators fit in AVX2's (kernels/gemm.cl, kernels/rnn.cl). wide_vectors() is the
  // device's default, native_float_width >= 16; each kernel's own choice, wide_tile(), is the
  // tuning's (gemm.register_tile, lstm.register_tile, gru.register_tile) where it has one.
  // $GESTURECL_REGISTER_TILE = "wide" or "passes" overrides both for every kernel (the tests run
  // both on any machine); any other value throws.
  bool wide_vectors() const { return wide_vectors_; }
  enum class TileUser { Gemm, Lstm, Gru };
  bool wide_tile(TileUser user) const { return wide_tiles_[int(user)]; }
  // The build option that gives a program the tile of `user`: -DGESTURECL_WIDE_VECTORS=1 or 0.
  std::string tile_option(TileUser user) const {
    return wide_tile(user) ? "-DGESTURECL_WIDE_VECTORS=1" : "-DGESTURECL_WIDE_VECTORS=0";
  }

  // How the recurrent layers of `user` (Lstm or Gru) run each time step: Fused, one kernel in
  // the CPU shape (a few work-items, each a register tile of sequences x units); Simt, one kernel
  // in the SIMT shape (a work-item per hidden unit of up to four sequences, in work-groups that
  // share the recurrent product: rnn.cl's RNN_SIMT_*); Gemm, a GEMM (the device's GEMM family) and a
  // pointwise kernel. The tuning's lstm.steps and gru.steps where it has them, else the
  // device's family (kernel_family(): cpu -> Fused, simt -> Simt); $GESTURECL_KERNEL_FAMILY
  // overrides the tuning, as for the batch norm.
  enum class RecurrentSteps { Fused, Simt, Gemm };
  RecurrentSteps recurrent_steps(TileUser user);
  static const char* steps_name(RecurrentSteps s) {
    return s == RecurrentSteps::Fused ? "fused" : s == RecurrentSteps::Simt ? "simt" : "gemm";
  }

  // The SIMT GEMM's shape (kernels/gemm_simt.cl): work-groups of up to group x group
  // work-items, each computing outputs x outputs of C; local: operands staged in local memory
  // in slices of `depth` along k (the default where local memory is on chip, CL_LOCAL), else
  // read directly. The tuning's gemm.simt_* where it has them, else 16, 4, 16 and the default.
  struct GemmSimtShape {
    int group = 16, outputs = 4, depth = 16;
    bool local = false;
  };
  const GemmSimtShape& gemm_simt() const { return gemm_simt_; }

  // Which shape of the kernel families that have two (so far the GEMM: kernels/gemm.cl and
  // kernels/gemm_simt.cl) this device gets. Cpu: few work-items, each with a large register
  // tile, no local memory (PoCL's CPU device, where a work-group is one task on one core).
  // Simt: work-groups of lanes that stage tiles in local memory (a GPU, a device whose local
  // memory is on chip, CL_LOCAL, or one whose kernels prefer work-groups in multiples of 32 or
  // more, as Mesa's llvmpipe, which runs work-items as vector lanes). Chosen from those
  // properties, never from names; $GESTURECL_KERNEL_FAMILY = "cpu" or "simt" overrides it (the
  // tests run both on any driver); any other value throws. Decided on the first call (the
  // preferred multiple needs a built kernel: smoke.cl's). It is the device's family: each
  // kernel's own comes from it unless the tuning says otherwise (gemm_family(), ...).
  enum class KernelFamily { Cpu, Simt };
  KernelFamily kernel_family();
  // Why kernel_family() chose as it did ("a GPU", "GESTURECL_KERNEL_FAMILY=simt", ...).
  const std::string& kernel_family_reason() {
    kernel_family();
    return family_reason_;
  }
  static const char* family_name(KernelFamily f) { return f == KernelFamily::Simt ? "simt" : "cpu"; }
  // The GEMM's family: the tuning's gemm.family where it has one, else kernel_family();
  // $GESTURECL_KERNEL_FAMILY overrides both.
  KernelFamily gemm_family();
  // Features per work-item of the batch-norm kernels (kernels/batchnorm.cl, BN_PER_ITEM): 16
  // as one float16 in the CPU family, 1 in the SIMT family; the tuning's
  // batchnorm.features_per_item where it has one; $GESTURECL_KERNEL_FAMILY overrides it.
  int batchnorm_features_per_item();

  // The program made of the given kernel files (concatenated in order, so a file of shared
  // helpers can come first), built with build_options() + " " + extra_options: built once per
  // context, and loaded from the program cache (backend/program_cache.hpp) where an earlier
  // process stored it, else built from source and stored there. Throws BuildError with the full
  // log on failure.
  const cl::Program& program(const std::vector<std::string>& files,
                             const std::string& extra_options = "");
  // The on-disk cache program() uses (ProgramCache::from_env() when the context was made), and
  // what it did in this context: programs loaded from it, and built from source (and stored).
  const ProgramCache& program_cache() const { return program_cache_; }
  int programs_loaded() const { return programs_loaded_; }
  int programs_built() const { return programs_built_; }
  // The cache's key of program(files, extra_options) on this device (ProgramCache::key).
  std::string program_key(const std::vector<std::string>& files, const std::string& extra_options = "") const;

  // Builds a program from source text that is not a kernel file (tests, probes). Not cached.
  cl::Program build_source(const std::string& label, const std::string& source,
                           const std::string& extra_options = "");

  // Waits for everything enqueued so far.
  void finish() const;

  // Whether this driver's profiling timestamps can time work (backend/profiling.hpp): probed
  // once, with two launches of a tiny kernel, on the first call. False as well when
  // $GESTURECL_IGNORE_TIMESTAMPS is set to anything but 0 (to test the wall-time fallback).
  bool timestamps_usable();

  // Kernel launches enqueued through this context so far (Kernel::launch counts them): the
  // benchmarks report launches per layer call.
  std::uint64_t launch_count() const { return launches_; }
  void count_launch() { ++launches_; }
  // The LaunchProfile recording this context's launches, or null (backend/profiling.hpp).
  LaunchProfile* launch_profile() const { return profile_; }
  void set_launch_profile(LaunchProfile* profile) { profile_ = profile; }
  // Times the host waited for the queue (blocking transfers, finish()): a training step should
  // wait only where a number must reach the host. The benchmarks report it per call.
  std::uint64_t host_wait_count() const { return host_waits_; }
  void count_host_wait() const { ++host_waits_; }

  // Device memory held by live Buffers of this context (sub-buffers are views and count
  // nothing), and the most it has held: the benchmarks report a step's peak.
  std::uint64_t allocated_bytes() const { return memory_->live; }
  std::uint64_t peak_allocated_bytes() const { return memory_->peak; }
  void reset_peak_allocated_bytes() { memory_->peak = memory_->live.load(); }

  // What a Buffer of `bytes` holds while it lives: counted here until the last copy of the
  // token is gone. Throws BackendError, before anything is allocated, when the buffer is larger
  // than the device's largest allocation (CL_DEVICE_MAX_MEM_ALLOC_SIZE) or would take the live
  // total past its global memory; `what` names the buffer's purpose when known.
  struct MemoryCounter {
    std::atomic<std::uint64_t> live{0}, peak{0};
  };
  class Allocation {
   public:
    Allocation(std::shared_ptr<MemoryCounter> counter, std::uint64_t bytes)
        : counter_(std::move(counter)), bytes_(bytes) {}
    ~Allocation() { counter_->live -= bytes_; }
    Allocation(const Allocation&) = delete;
    Allocation& operator=(const Allocation&) = delete;

   private:
    std::shared_ptr<MemoryCounter> counter_;
    std::uint64_t bytes_;
  };
  std::shared_ptr<Allocation> reserve(std::uint64_t bytes);

 private:
  DeviceInfo device_;
  cl::Context context_;
  cl::CommandQueue queue_;
  std::string base_options_;
  Tuning tuning_;
  ProgramCache program_cache_ = ProgramCache::from_env();
  int programs_loaded_ = 0, programs_built_ = 0;
  int stores_refused_ = -1;  // the cache's no-store note for this device: -1 not read yet
  // program()'s build: from the cache's binary where it has one that loads, else from source
  // (then stored).
  cl::Program build_cached(const std::string& label, const std::string& source, const std::string& extra_options);
  static std::string program_source(const std::vector<std::string>& files);
  std::string source_key(const std::string& source, const std::string& extra_options) const;
  bool wide_vectors_ = false;
  bool wide_tiles_[3] = {false, false, false};
  GemmSimtShape gemm_simt_;
  int family_ = -1;  // KernelFamily, -1 until kernel_family() decides
  std::string family_reason_;
  std::uint64_t launches_ = 0;
  LaunchProfile* profile_ = nullptr;
  mutable std::atomic<std::uint64_t> host_waits_{0};
  std::shared_ptr<MemoryCounter> memory_ = std::make_shared<MemoryCounter>();
  std::mutex mutex_;
  int timestamps_usable_ = -1;  // -1: not probed yet
  std::map<std::pair<std::string, std::string>, std::unique_ptr<cl::Program>> programs_;
};

}  // namespace gesturecl
