// libFuzzer target: the phase annotation readers. The first byte picks the format: TSV, ELAN
// (.eaf) or ANVIL (.anvil); the segments are then turned into frame labels for a 60 s take.
// Seeds: synth's TSVs and small ELAN / ANVIL files.
#include "data/phases.hpp"
#include "fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* names[] = {"input.tsv", "input.eaf", "input.anvil"};
  const std::string path = gesturecl::fuzz::input_file(data + 1, size - 1, names[data[0] % 3]);
  gesturecl::fuzz::expect_clean([&] {
    const auto segments = gesturecl::data::read_phases(path);
    gesturecl::data::frame_labels(segments, 6000, 100.0, 6, 60.0);
  });
  return 0;
}
