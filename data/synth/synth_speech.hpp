// The speech of the synthetic corpus (`gesturecl synth`): sentences built from the project's
// word lists (data/synth/synth_speech.cpp) by simple grammar templates, spoken by the espeak-ng program
// (US English, one process per sentence) with a rate, pitch and pitch range drawn per sentence
// and one or two emphasised words (SSML <prosody range>, <emphasis>),
// separated by pauses of varied length and, now and then, a long silence. So the prosody varies
// from sentence to sentence, and the pitch accents fall on the emphasised words.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "data/audio.hpp"

namespace gesturecl::data {

struct SpokenSentence {
  std::string text;     // the SSML that was spoken
  double start = 0, end = 0;  // seconds in the take
};

struct SynthSpeech {
  Audio audio;  // mono, espeak-ng's rate (22050 Hz)
  std::vector<SpokenSentence> sentences;
};

// About `seconds` of speech and pauses (it ends after the sentence that crosses it).
SynthSpeech synthesize_speech(double seconds, std::mt19937_64& rng);

// One sentence of the generator (for tests and the docs): plain text and its SSML.
std::pair<std::string, std::string> make_sentence(std::mt19937_64& rng);

}  // namespace gesturecl::data
