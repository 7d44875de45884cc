#include <unistd.h>

#include <climits>
#include <memory>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "app/command.hpp"

namespace gesturecl::app {

namespace {

struct BenchArgs {
  bool short_mode = false;
  std::string kernel_profile;  // "" off, "kernel" or "range"
  std::string json;
  std::vector<std::string> extra;  // Google Benchmark's own flags
};

// The benchmarks live in their own binary (Google Benchmark owns its main and flags); this
// runs it from beside the gesturecl binary: <dir of gesturecl>/bench/gesturecl_bench.
int run_bench(const GlobalOptions& global, const BenchArgs& a) {
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::cerr << "gesturecl: error: cannot find the gesturecl binary's folder\n";
    return 1;
  }
  self[n] = '\0';
  std::string dir(self);
  dir = dir.substr(0, dir.find_last_of('/'));
  const std::string bench = dir + "/bench/gesturecl_bench";
  if (access(bench.c_str(), X_OK) != 0) {
    std::cerr << "gesturecl: error: " << bench
              << " not found; build with -DGESTURECL_BUILD_BENCH=ON (the default)\n";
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
