#include "io/resources.hpp"

#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <filesystem>

#include "io/error.hpp"

namespace gesturecl::io {

namespace fs = std::filesystem;

std::string executable_dir() {
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) throw InputError("/proc/self/exe: cannot find the running binary's folder");
  self[n] = '\0';
  return fs::path(self).parent_path().string();
}

std::string resource_dir(const std::string& name) {
  std::error_code ec;
  if (const char* env = std::getenv("GESTURECL_DATA_DIR"); env != nullptr && *env != '\0') {
    const fs::path p = fs::path(env) / name;
    if (!fs::is_directory(p, ec)) throw InputError(p.string() + ": no such folder (GESTURECL_DATA_DIR=" + env + ")");
    return p.string();
  }
  const fs::path exe = fs::weakly_canonical(executable_dir(), ec);
  const fs::path build = fs::weakly_canonical(GESTURECL_BINARY_DIR, ec);
  const auto [b, e] = std::mismatch(build.begin(), build.end(), exe.begin(), exe.end());
  if (b == build.end()) return (fs::path(GESTURECL_SOURCE_DIR) / name).string();  // in the build tree
  const fs::path installed = exe.parent_path() / "share" / "gesturecl" / name;
  if (!fs::is_directory(installed, ec)) {
    throw InputError(installed.string() + ": gesturecl's " + name + " folder is missing (install with cmake --install, "
                     "or set GESTURECL_DATA_DIR to the folder that holds " + name + "/)");
  }
  return installed.string();
}

}  // namespace gesturecl::io
