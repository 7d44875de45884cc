#include "backend/kernel_source.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "backend/error.hpp"
#include "backend/embedded_kernels.hpp"

namespace gesturecl {

std::string kernel_source(const std::string& file) {
  if (const char* dir = std::getenv("GESTURECL_KERNEL_DIR"); dir != nullptr && *dir != '\0') {
    const std::string path = std::string(dir) + "/" + file;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      throw BackendError("GESTURECL_KERNEL_DIR is set to '" + std::string(dir) +
                         "', but the kernel file '" + path + "' cannot be read");
    }
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }
  for (std::size_t i = 0; i < embedded::kernel_file_count; ++i) {
    if (file == embedded::kernel_files[i].name) return embedded::kernel_files[i].text;
  }
  std::string known;
  for (const std::string& name : embedded_kernel_files()) known += " " + name;
  throw BackendError("no embedded kernel file named '" + file + "'; embedded:" + known);
}

std::vector<std::string> embedded_kernel_files() {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < embedded::kernel_file_count; ++i) {
    names.emplace_back(embedded::kernel_files[i].name);
  }
  return names;
}

}  // namespace gesturecl
