// `gesturecl synth -o DIR [--minutes N] [--seed S] [--take-seconds T]`: writes the synthetic
// speech-gesture corpus (data/synth/synth_corpus.hpp), a line per take.
#include <chrono>
#include <iostream>
#include <memory>

#include "app/command.hpp"
#include "io/text.hpp"
#include "data/synth/synth_corpus.hpp"

namespace gesturecl::app {

namespace {

struct SynthArgs {
  std::string dir;
  double minutes = 10, take_seconds = 60;
  std::string seed = "1";
};

int run_synth(const SynthArgs& args) {
  const std::string& dir = args.dir;
  const double minutes = args.minutes, take_seconds = args.take_seconds;
  const std::uint64_t seed = seed_value(args.seed);
  data::SynthOptions o;
  o.minutes = minutes;
  o.seed = seed;
  o.take_seconds = take_seconds;
  std::cout << "synth: " << minutes << " min, seed " << seed << " -> " << dir << std::endl;
  const auto t0 = std::chrono::steady_clock::now();
  const data::SynthSummary s =
      data::synthesize_corpus(dir, o, [](const std::string& line) { std::cout << "  " << line << std::endl; });
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "synth: " << io::count(s.takes, "take") << ", " << io::number(s.seconds / 60.0) << " min, "
            << io::count(s.strokes, "stroke") << " in " << io::number(secs) << " s (the corpus is synthetic: docs/data.md, \"Synthetic corpus\")" << std::endl;
  return 0;
}

}  // namespace

Command add_synth_command(CLI::App& cli, const GlobalOptions&) {
  CLI::App* sub = cli.add_subcommand("synth", "Write a synthetic speech-gesture corpus (espeak-ng speech, procedural "
                                              "gestures timed by its prosody): per take a WAV, a 120 fps BVH and a phase TSV");
  auto args = std::make_shared<SynthArgs>();
  sub->add_option("-o,--output", args->dir, "folder to write")->required()->check(kNonEmptyPath);
  sub->add_option("--minutes", args->minutes, "length of the corpus in minutes (default 10)")
      ->check(CLI::Range(0.05, 10000.0));
  sub->add_option("--seed", args->seed, "seed, an integer in [0, 2^64): the same seed and length give the same files "
                                        "(default 1)")->check(kSeed);
  sub->add_option("--take-seconds", args->take_seconds, "length of a take in seconds (default 60)")
      ->check(CLI::Range(5.0, 3600.0));
  return {sub, [args] { return run_synth(*args); }, false};
}

}  // namespace gesturecl::app
