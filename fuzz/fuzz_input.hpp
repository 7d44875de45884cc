// What every fuzz target shares: the input written to a file of the reader's extension (the
// readers take paths, as the commands do), and the rule that decides a finding. A reader may
// refuse an input with any std::exception carrying a message (that is a clean refusal); it may
// not crash, trip a sanitizer, hang (libFuzzer's -timeout), exceed the memory limit
// (-rss_limit_mb, -malloc_limit_mb), or throw std::bad_alloc / std::length_error (a size taken
// from the input unchecked): those abort, and libFuzzer saves the input.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <new>
#include <stdexcept>
#include <string>

namespace gesturecl::fuzz {

// A per-process folder under $TMPDIR (removed at exit), and the input at NAME there.
inline std::string input_file(const uint8_t* data, size_t size, const std::string& name) {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("gesturecl_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    static const std::string keep = d.string();
    std::atexit([] { std::error_code ec; std::filesystem::remove_all(keep, ec); });
    return d;
  }();
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

inline std::string folder() { return std::filesystem::path(input_file(nullptr, 0, ".probe")).parent_path().string(); }

// Runs the reader: a refusal with a message passes; what must never happen aborts.
template <typename F>
void expect_clean(F&& read) {
  try {
    read();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "finding: std::bad_alloc (a size from the input, unchecked)\n");
    std::abort();
  } catch (const std::length_error& e) {
    std::fprintf(stderr, "finding: std::length_error: %s\n", e.what());
    std::abort();
  } catch (const std::exception& e) {
    if (e.what() == nullptr || e.what()[0] == '\0') {
      std::fprintf(stderr, "finding: an exception without a message\n");
      std::abort();
    }
  }
}

}  // namespace gesturecl::fuzz
