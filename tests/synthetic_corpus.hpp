// A small synthetic corpus (`gesturecl synth`: 30 s, seed 11, one take), generated once per test
// process into a temporary folder and removed at exit, so that the data pipeline's tests run on
// generated takes as well as on the real recordings. Empty when espeak-ng is missing.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include "data/synth/synth_corpus.hpp"

namespace gesturecl::testing {

inline const std::string& synthetic_corpus() {
  static const std::string dir = [] {
    if (std::system("command -v espeak-ng >/dev/null 2>&1") != 0) return std::string();
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("gesturecl_test_corpus_" + std::to_string(::getpid()));
    data::SynthOptions o;
    o.minutes = 0.5;
    o.seed = 11;
    o.take_seconds = 30;
    data::synthesize_corpus(d.string(), o, [](const std::string&) {});
    static const std::string keep = d.string();
    std::atexit([] { std::filesystem::remove_all(keep); });
    return d.string();
  }();
  return dir;
}

}  // namespace gesturecl::testing
