// libFuzzer target: motion import (our BVH text check, then assimp, then our forward
// kinematics). The first byte picks the extension: even BVH, odd FBX (assimp's FBX reader is
// not instrumented, so only its crashes count there). Seeds: synth's BVH, assimp's test models.
#include "data/motion.hpp"
#include "fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string path = gesturecl::fuzz::input_file(data + 1, size - 1, data[0] % 2 ? "input.fbx" : "input.bvh");
  gesturecl::fuzz::expect_clean([&] {
    gesturecl::data::ImportOptions o;
    o.lock_root = true;
    const gesturecl::data::MotionClip clip = gesturecl::data::import_motion(path, o);
    if (clip.frames > 1) gesturecl::data::resample_motion(clip, 100.0);
  });
  return 0;
}
