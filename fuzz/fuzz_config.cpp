// libFuzzer target: the TOML config (config::parse_config, every table and the size checks) and
// joint maps (config::load_joint_map); the first byte picks which. Seeds: configs/*.toml and
// configs/joint_maps/*.toml.
#include "fuzz/fuzz_input.hpp"
#include "config/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  if (data[0] % 2 == 0) {
    const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
    gesturecl::fuzz::expect_clean([&] { gesturecl::config::parse_config(text, "input.toml"); });
  } else {
    const std::string path = gesturecl::fuzz::input_file(data + 1, size - 1, "map.toml");
    gesturecl::fuzz::expect_clean([&] { gesturecl::config::load_joint_map(path); });
  }
  return 0;
}
