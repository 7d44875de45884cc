// libFuzzer target: safetensors files as checkpoints (the reader, the checkpoint metadata) and
// as prepared takes (data::read_take). Seeds: an init checkpoint and a cache's take files.
#include "fuzz/fuzz_input.hpp"
#include "nn/checkpoint.hpp"
#include "io/safetensors.hpp"
#include "data/dataset_cache.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = gesturecl::fuzz::input_file(data, size, "input.safetensors");
  gesturecl::fuzz::expect_clean([&] {
    const gesturecl::io::TensorFile f = gesturecl::io::read_safetensors(path);
    gesturecl::nn::checkpoint_info(f, path);
  });
  gesturecl::fuzz::expect_clean([&] { gesturecl::data::read_take(path); });
  return 0;
}
