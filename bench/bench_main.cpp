// gesturecl_bench: every benchmark of the project in one binary (also `gesturecl bench`).
//   gesturecl_bench [--short] [--kernel-profile[=range]] [--json OUT] [Google Benchmark flags]
// --json OUT writes Google Benchmark's JSON (every case with our counters) to OUT, atomically
// (OUT.tmp renamed once the run is complete), with a context block that says what was measured:
// the device, its driver and platform, the CPU, the build, the compiler, the project's version
// and commit, and whether times are device or wall time.
// --short runs a subset with few iterations (CI; under 3 minutes on 2 cores) and does not judge
// the figures. --kernel-profile prints each case's per-kernel breakdown (bench_util.hpp). The device is $GESTURECL_DEVICE or the default one.
#include <array>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "bench/bench_util.hpp"

namespace {

// The first line of `command`'s output, or "unknown".
std::string first_line_of(const std::string& command) {
  std::array<char, 256> buffer{};
  std::string out;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    if (fgets(buffer.data(), buffer.size(), pipe) != nullptr) out = buffer.data();
    pclose(pipe);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out.empty() ? "unknown" : out;
}

std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return "unknown";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  std::string json_out;
  std::deque<std::string> owned;  // the rewritten arguments (a deque keeps their addresses)
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0 || std::strncmp(argv[i], "--json=", 7) == 0) {
      if (argv[i][6] == '=') {
        json_out = argv[i] + 7;
      } else if (i + 1 < argc) {
        json_out = argv[++i];
      }
      if (json_out.empty()) {
        std::cerr << "gesturecl_bench: error: --json needs a file name\n";
        return 1;
      }
      owned.push_back("--benchmark_out=" + json_out + ".tmp");
      owned.push_back("--benchmark_out_format=json");
      args.push_back(owned[owned.size() - 2].data());
      args.push_back(owned.back().data());
    } else if (std::strcmp(argv[i], "--short") == 0) gesturecl::bench::set_short_mode(true);
    else if (std::strcmp(argv[i], "--kernel-profile") == 0) gesturecl::bench::set_kernel_profile_mode(true, false);
    else if (std::strcmp(argv[i], "--kernel-profile=range") == 0) gesturecl::bench::set_kernel_profile_mode(true, true);
    else args.push_back(argv[i]);
  }
  // Short mode repeats every case three times (unless told otherwise), so that a CI run has a
  // median and a spread of each ratio; the console shows the aggregates, the JSON every run.
  bool repetitions_given = false;
  for (const char* a : args) repetitions_given = repetitions_given || std::strncmp(a, "--benchmark_repetitions", 23) == 0;
  if (gesturecl::bench::short_mode() && !repetitions_given) {
    owned.push_back("--benchmark_repetitions=3");
    args.push_back(owned.back().data());
    owned.push_back("--benchmark_display_aggregates_only=true");
    args.push_back(owned.back().data());
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  try {
    gesturecl::Context& ctx = gesturecl::bench::bench_context();
    std::cerr << "gesturecl_bench on " << ctx.device().label()
              << (gesturecl::bench::short_mode() ? " (short mode)" : "") << ", tuning: "
              << (ctx.tuning().empty() ? "defaults" : ctx.tuning().source) << "\n";
    const bool timed = ctx.timestamps_usable();
    const gesturecl::DeviceInfo& d = ctx.device();
    benchmark::AddCustomContext("timing", timed ? "device" : "wall");
    benchmark::AddCustomContext("gesturecl_device", d.device_name);
    benchmark::AddCustomContext("gesturecl_device_type", d.type);
    benchmark::AddCustomContext("gesturecl_device_version", d.device_version);
    benchmark::AddCustomContext("gesturecl_driver_version", d.driver_version);
    benchmark::AddCustomContext("gesturecl_platform", d.platform_name);
    benchmark::AddCustomContext("gesturecl_platform_version", d.platform_version);
    benchmark::AddCustomContext("gesturecl_compute_units", std::to_string(d.compute_units));
    benchmark::AddCustomContext("gesturecl_tuning", ctx.tuning().empty() ? "defaults"
                                                                        : ctx.tuning().source + ": " + ctx.tuning().describe());
    benchmark::AddCustomContext("cpu_model", cpu_model());
    benchmark::AddCustomContext("build_type", GESTURECL_BUILD_TYPE);
#ifdef __clang__
    benchmark::AddCustomContext("compiler", "clang " __clang_version__);
#else
    benchmark::AddCustomContext("compiler", "g++ " __VERSION__);
#endif
    benchmark::AddCustomContext("gesturecl_version", GESTURECL_VERSION);
    benchmark::AddCustomContext("gesturecl_commit",
                                first_line_of("git -C '" GESTURECL_SOURCE_DIR "' rev-parse HEAD 2>/dev/null"));
    benchmark::AddCustomContext("mode", gesturecl::bench::short_mode() ? "short" : "full");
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
  gesturecl::bench::register_tensor_ops_benchmarks();
  gesturecl::bench::register_recurrent_benchmarks();
  gesturecl::bench::register_minibatch_benchmarks();
  gesturecl::bench::register_training_step_benchmarks();
  gesturecl::bench::register_generator_benchmarks();
  gesturecl::bench::register_stream_benchmarks();
  try {
    benchmark::RunSpecifiedBenchmarks();
  } catch (const std::exception& e) {
    // A case that throws (a driver error, a size the device refuses) ends the run with its
    // message instead of std::terminate.
    std::cerr << "gesturecl_bench: error: " << e.what() << "\n";
    benchmark::Shutdown();
    if (!json_out.empty()) std::remove((json_out + ".tmp").c_str());
    return 1;
  }
  benchmark::Shutdown();
  if (!json_out.empty()) {
    // Google Benchmark wrote OUT.tmp; OUT appears only once the whole run has finished.
    if (std::rename((json_out + ".tmp").c_str(), json_out.c_str()) != 0) {
      std::cerr << "gesturecl_bench: error: cannot write " << json_out << ": " << std::strerror(errno) << "\n";
      return 1;
    }
    std::cerr << "gesturecl_bench: wrote " << json_out << "\n";
  }
  return 0;
}
