// What tests that touch files share: a scratch folder removed when the test ends, the source
// tree's path (GESTURECL_SOURCE_DIR, set for every test binary by tests/CMakeLists.txt), and the
// check that a call is refused with a message containing given parts (the file, the problem).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>
#include <string>
#include <unistd.h>

#ifndef GESTURECL_SOURCE_DIR
#error "GESTURECL_SOURCE_DIR must point at the source tree (set by tests/CMakeLists.txt)"
#endif

namespace gesturecl::testing {

// A fresh folder under the system's temporary directory, named after `stem` and the process.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& stem)
      : path_(std::filesystem::temp_directory_path() / (stem + "_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// f() must throw Error, and its message must contain every part.
template <typename Error, typename F>
void expect_refusal(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one containing '" << *parts.begin() << "'";
  } catch (const Error& e) {
    for (const std::string& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

}  // namespace gesturecl::testing
