// `gesturecl synth -o DIR [--minutes N] [--seed S] [--take-seconds T]`: writes the synthetic
// speech-gesture corpus (data/synth_corpus.hpp), a line per take.
#include <chrono>
#include <iostream>

#include "app/commands.hpp"
#include "data/synth_corpus.hpp"

namespace gesturecl::app {

int run_synth(const std::string& dir, double minutes, std::uint64_t seed, double take_seconds) {
  data::SynthOptions o;
  o.minutes = minutes;
  o.seed = seed;
  o.take_seconds = take_seconds;
  std::cout << "synth: " << minutes << " min, seed " << seed << " -> " << dir << std::endl;
  const auto t0 = std::chrono::steady_clock::now();
  const data::SynthSummary s =
      data::synthesize_corpus(dir, o, [](const std::string& line) { std::cout << "  " << line << std::endl; });
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "synth: " << s.takes << " takes, " << s.seconds / 60.0 << " min, " << s.strokes << " strokes in "
            << secs << " s (the corpus is synthetic: README, \"Synthetic corpus\")" << std::endl;
  return 0;
}

}  // namespace gesturecl::app
