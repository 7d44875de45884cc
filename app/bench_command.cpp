#include <unistd.h>

#include <memory>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "app/command.hpp"
#include "io/resources.hpp"

namespace gesturecl::app {

namespace {

struct BenchArgs {
  bool short_mode = false;
  std::string kernel_profile;  // "" off, "kernel" or "range"
  std::string json;
  std::vector<std::string> extra;  // Google Benchmark's own flags
};

// The benchmarks live in their own binary (Google Benchmark owns its main and flags); this
// runs it from beside the gesturecl binary.
int run_bench(const GlobalOptions& global, const BenchArgs& a) {
  // Beside gesturecl in the build tree (build/bench/), in PREFIX/libexec/gesturecl/ installed.
  const std::string dir = io::executable_dir();
  std::string bench = dir + "/bench/gesturecl_bench";
  if (access(bench.c_str(), X_OK) != 0) bench = dir + "/../libexec/gesturecl/gesturecl_bench";
  if (access(bench.c_str(), X_OK) != 0) {
    std::cerr << "gesturecl: error: the benchmark binary is in neither " << dir << "/bench/ nor " << dir
              << "/../libexec/gesturecl/; build with -DGESTURECL_BUILD_BENCH=ON (the default)\n";
    return 1;
  }
  if (!global.device.empty()) setenv("GESTURECL_DEVICE", global.device.c_str(), 1);
  std::vector<std::string> args{bench};
  if (a.short_mode) args.emplace_back("--short");
  if (a.kernel_profile == "kernel") args.emplace_back("--kernel-profile");
  if (a.kernel_profile == "range") args.emplace_back("--kernel-profile=range");
  if (!a.json.empty()) args.push_back("--json=" + a.json);
  args.insert(args.end(), a.extra.begin(), a.extra.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(bench.c_str(), argv.data());
  std::cerr << "gesturecl: error: cannot run " << bench << ": " << std::strerror(errno) << "\n";
  return 1;
}

}  // namespace

Command add_bench_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand(
      "bench", "Run the kernel benchmarks beside their peers (oneDNN, Eigen); Google Benchmark's own flags "
               "(--benchmark_filter=lstm, --benchmark_repetitions=5, ...) pass through");
  auto args = std::make_shared<BenchArgs>();
  sub->add_flag("--short", args->short_mode, "the CI subset, each case 3 times (under 3 minutes on 2 cores)");
  sub->add_flag("--kernel-profile{kernel}", args->kernel_profile,
                "after each case, where one call's device time went kernel by kernel; --kernel-profile=range "
                "also tells a kernel's launches apart by their global range")
      ->check(CLI::IsMember({"kernel", "range"}));
  sub->add_option("--json", args->json, "also write Google Benchmark's JSON with our counters and the context to "
                                        "this file (written as OUT.tmp, renamed when the run completes)")
      ->check(kNonEmptyPath);
  sub->allow_extras();
  CLI::App* self = sub;
  return {sub, [&global, args, self] {
            args->extra = self->remaining();
            return run_bench(global, *args);
          }, true};
}

}  // namespace gesturecl::app
