// gesturecl_bench: every benchmark of the project in one binary (also `gesturecl bench`).
//   gesturecl_bench [--short] [--kernel_profile[=range]] [Google Benchmark flags]
// --short runs a subset with few iterations (CI; under 3 minutes on 2 cores) and does not judge
// the figures. --kernel_profile prints each case's per-kernel breakdown (bench_util.hpp). The device is $GESTURECL_DEVICE or the default one.
#include <cstring>
#include <iostream>
#include <vector>

#include "bench/bench_util.hpp"

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--short") == 0) gesturecl::bench::set_short_mode(true);
    else if (std::strcmp(argv[i], "--kernel_profile") == 0) gesturecl::bench::set_kernel_profile_mode(true, false);
    else if (std::strcmp(argv[i], "--kernel_profile=range") == 0) gesturecl::bench::set_kernel_profile_mode(true, true);
    else args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  try {
    gesturecl::Context& ctx = gesturecl::bench::bench_context();
    std::cerr << "gesturecl_bench on " << ctx.device().label()
              << (gesturecl::bench::short_mode() ? " (short mode)" : "") << "\n";
    const bool timed = ctx.timestamps_usable();
    benchmark::AddCustomContext("timing", timed ? "device" : "wall");
    if (!timed) {
      std::cerr << "note: " << ctx.device().device_name
                << " gives unusable profiling timestamps (zero, or not in order): every time "
                   "below, 'Time' and 'wall_ms' alike, is wall time around the work and a "
                   "clFinish\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "gesturecl_bench: error: " << e.what() << "\n";
    return 1;
  }
  gesturecl::bench::register_backend_benchmarks();
  gesturecl::bench::register_gemm_benchmarks();
  gesturecl::bench::register_dropout_benchmarks();
  gesturecl::bench::register_recurrent_benchmarks();
  gesturecl::bench::register_minibatch_benchmarks();
  gesturecl::bench::register_training_step_benchmarks();
  gesturecl::bench::register_generator_benchmarks();
  try {
    benchmark::RunSpecifiedBenchmarks();
  } catch (const std::exception& e) {
    // A case that throws (a driver error, a size the device refuses) ends the run with its
    // message instead of std::terminate.
    std::cerr << "gesturecl_bench: error: " << e.what() << "\n";
    benchmark::Shutdown();
    return 1;
  }
  benchmark::Shutdown();
  return 0;
}
