#include <unistd.h>

#include <climits>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "app/commands.hpp"

namespace gesturecl::app {

// The benchmarks live in their own binary (Google Benchmark owns its main and flags); this
// runs it from beside the gesturecl binary: <dir of gesturecl>/bench/gesturecl_bench.
int run_bench(const GlobalOptions& global, bool short_mode, const std::vector<std::string>& extra) {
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
  if (short_mode) args.emplace_back("--short");
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(bench.c_str(), argv.data());
  std::cerr << "gesturecl: error: cannot run " << bench << ": " << std::strerror(errno) << "\n";
  return 1;
}

}  // namespace gesturecl::app
