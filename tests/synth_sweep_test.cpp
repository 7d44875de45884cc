// No phase of a synthetic take reaches past its end, whatever the seed and the length
// (data/synth/synth_motion.cpp): every take passes prepare's check of its phases against the take
// (data::frame_labels, which refused synth_006 of `make demo`'s corpus before: a stroke's hold
// ended 0.16 s after its 60 s take). The takes are made as `gesturecl synth` makes the first
// take of a corpus (the same seeding, speech and motion), without writing files.
//
// The sweep: seeds 1-50, each 20-26 s long, and every seventh seed one of 37, 60, 97, 150,
// 300 and 600 s (2,400 s of speech, about 4 minutes on 2 cores: synthesis, resampling and
// pitch). By default seeds 1-14 (380 s of speech, about 20 s; label `slow`);
// GESTURECL_SYNTH_SEEDS=N sweeps seeds 1-N, 50 the whole sweep.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "data/audio.hpp"
#include "data/phases.hpp"
#include "data/synth/synth_motion.hpp"
#include "data/synth/synth_speech.hpp"

namespace gesturecl {
namespace {

TEST(SynthSweep, NoPhaseReachesPastItsTake) {
  const char* env = std::getenv("GESTURECL_SYNTH_SEEDS");
  const std::uint64_t seeds = env ? std::strtoull(env, nullptr, 10) : 14;
  ASSERT_GE(seeds, 1u);
  double total = 0;
  const double lengths[] = {37, 60, 97, 150, 300, 600};
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    const double seconds = seed % 7 == 0 ? lengths[(seed / 7 - 1) % 6] : 20.0 + double(seed % 7);
    std::seed_seq seq{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(0)};
    std::mt19937_64 rng(seq);
    data::SynthSpeech speech = data::synthesize_speech(seconds, rng);
    speech.audio.samples.resize(size_t(seconds * speech.audio.sample_rate), 0.0f);
    const data::SynthMotion motion = data::synthesize_motion(data::resample(speech.audio, 16000), seconds, rng);
    ASSERT_FALSE(motion.phases.empty());
    EXPECT_LE(motion.phases.back().end, seconds) << "seed " << seed << ", " << seconds << " s";
    for (const data::PhaseSegment& p : motion.phases)
      EXPECT_LE(p.end, seconds) << "seed " << seed << ": " << data::phase_name(p.phase) << " " << p.start << "-" << p.end;
    EXPECT_NO_THROW(data::frame_labels(motion.phases, int(std::floor(seconds * 100)), 100.0, 6, seconds))
        << "seed " << seed << ", " << seconds << " s";
    total += seconds;
  }
  std::cout << "  " << seeds << " seeds, " << total << " s of synthetic takes\n";
}

}  // namespace
}  // namespace gesturecl
