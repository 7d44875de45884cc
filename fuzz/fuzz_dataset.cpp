// libFuzzer target: a prepared cache's index (dataset.json) beside one valid take, read by
// data::read_cache as `init --dataset`, `train` and `eval` do. The take is written once from
// $GESTURECL_FUZZ_TAKE (scripts/fuzz.sh sets it; without it the index refers to no take).
// Seeds: a real dataset.json.
#include <cstdlib>
#include <filesystem>

#include "fuzz/fuzz_input.hpp"
#include "data/dataset_cache.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const std::string cache = [] {
    const fs::path d = fs::path(gesturecl::fuzz::folder()) / "cache";
    fs::create_directories(d / "takes");
    if (const char* take = std::getenv("GESTURECL_FUZZ_TAKE")) {
      std::error_code ec;
      fs::copy_file(take, d / "takes" / fs::path(take).filename(), fs::copy_options::overwrite_existing, ec);
    }
    return d.string();
  }();
  std::ofstream(cache + "/dataset.json", std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  gesturecl::fuzz::expect_clean([&] { gesturecl::data::read_cache(cache); });
  return 0;
}
