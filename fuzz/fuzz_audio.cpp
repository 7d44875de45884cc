// libFuzzer target: the audio layer (libsndfile's WAV/FLAC/... readers through data::read_audio,
// then the resampling to 16 kHz that the features read). Seeds: the corpus' WAVs.
#include "data/audio.hpp"
#include "fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = gesturecl::fuzz::input_file(data, size, "input.wav");
  gesturecl::fuzz::expect_clean([&] {
    const gesturecl::data::Audio a = gesturecl::data::read_audio(path);
    if (a.seconds() < 30) gesturecl::data::resample(a, 16000);
  });
  return 0;
}
