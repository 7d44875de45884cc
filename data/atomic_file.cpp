#include "data/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "data/audio.hpp"  // DataError

namespace gesturecl::data {

void write_file_atomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  errno = 0;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw DataError(path + ": cannot write (" + std::strerror(errno) + ")");
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.flush();
    if (!out) {
      const std::string why = errno ? std::strerror(errno) : "write failed";
      out.close();
      std::remove(tmp.c_str());
      throw DataError(path + ": cannot write (" + why + "); the previous file, if any, is kept");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw DataError(path + ": cannot rename " + tmp + " over it: " + ec.message());
  }
}

}  // namespace gesturecl::data
