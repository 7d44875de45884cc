#include "data/synth/synth_speech.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace gesturecl::data {

namespace {

// The project's word lists (common English words, so that espeak-ng says them well).
const std::vector<std::string> kDeterminers = {"the", "a", "this", "that", "every", "some", "my", "your", "our", "one"};
const std::vector<std::string> kAdjectives = {
    "small", "old", "green", "quiet", "heavy", "bright", "long", "simple", "strange", "early", "warm", "cold",
    "wide", "narrow", "happy", "busy", "empty", "huge", "tiny", "gentle", "sudden", "honest", "careful", "famous"};
const std::vector<std::string> kNouns = {
    "river", "house", "window", "teacher", "garden", "mountain", "letter", "question", "problem", "morning",
    "doctor", "city", "story", "picture", "market", "student", "table", "engine", "forest", "journey", "bridge",
    "answer", "village", "season", "machine", "friend", "idea", "island", "road", "evening"};
const std::vector<std::string> kVerbs = {
    "found", "opened", "carried", "watched", "painted", "explained", "changed", "followed", "crossed", "built",
    "remembered", "described", "moved", "lifted", "showed", "needed", "started", "finished", "visited", "wanted"};
const std::vector<std::string> kPrepositions = {"near", "behind", "across", "under", "beside", "after", "before", "inside"};
const std::vector<std::string> kOpeners = {"well", "so", "actually", "honestly", "and then", "you know", "but", "now"};

template <typename T>
const T& pick(const std::vector<T>& v, std::mt19937_64& rng) {
  return v[size_t(rng() % v.size())];
}
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (double(rng() >> 11) * (1.0 / 9007199254740992.0));
}

// espeak-ng carries state from one utterance to the next inside a process (the same sentence
// twice gives different samples, even after a warm-up sentence), so each sentence is spoken by
// its own `espeak-ng` process: its audio then depends on its text and parameters alone, and a
// seed gives the same take whatever ran before it.
Audio speak(const std::string& ssml, int rate_wpm, int pitch) {
  // A private folder for the sentence's text and audio, removed when the process ends.
  struct Scratch {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("gesturecl_espeak_" + std::to_string(::getpid()));
    Scratch() { std::filesystem::create_directories(path); }
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Scratch scratch;
  const std::filesystem::path& dir = scratch.path;
  const std::string text = (dir / "sentence.ssml").string(), wav = (dir / "sentence.wav").string();
  {
    std::ofstream o(text);
    o << ssml;
  }
  const std::string cmd = "espeak-ng -v en-us -m -s " + std::to_string(rate_wpm) + " -p " + std::to_string(pitch) +
                          " -f '" + text + "' -w '" + wav + "' 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    throw DataError("espeak-ng failed (is the espeak-ng program installed?): " + cmd);
  }
  return read_audio(wav);
}

}  // namespace

std::pair<std::string, std::string> make_sentence(std::mt19937_64& rng) {
  // Templates of noun phrases (NP) and clauses; one or two content words carry the emphasis.
  std::vector<std::pair<std::string, bool>> words;  // word, content word
  const auto np = [&] {
    words.push_back({pick(kDeterminers, rng), false});
    if (rng() % 2) words.push_back({pick(kAdjectives, rng), true});
    words.push_back({pick(kNouns, rng), true});
  };
  if (rng() % 4 == 0) words.push_back({pick(kOpeners, rng), false});
  np();
  words.push_back({pick(kVerbs, rng), true});
  np();
  if (rng() % 2) {
    words.push_back({pick(kPrepositions, rng), false});
    np();
  }
  std::vector<size_t> content;
  for (size_t i = 0; i < words.size(); ++i)
    if (words[i].second) content.push_back(i);
  const size_t emphasised = 1 + rng() % 2;
  std::vector<bool> strong(words.size(), false);
  for (size_t k = 0; k < emphasised && !content.empty(); ++k) strong[content[size_t(rng() % content.size())]] = true;
  static const char* kRanges[] = {"low", "medium", "high", "x-high"};
  std::string plain, ssml = std::string("<speak><prosody range=\"") + kRanges[rng() % 4] + "\">";
  for (size_t i = 0; i < words.size(); ++i) {
    plain += (i ? " " : "") + words[i].first;
    ssml += (i ? " " : "");
    ssml += strong[i] ? "<emphasis level=\"strong\">" + words[i].first + "</emphasis>" : words[i].first;
  }
  plain += ".";
  ssml += ".</prosody></speak>";
  return {plain, ssml};
}

SynthSpeech synthesize_speech(double seconds, std::mt19937_64& rng) {
  SynthSpeech out;
  int rate = 0;
  std::vector<float>& pcm = out.audio.samples;
  const auto silence = [&](double s) { pcm.insert(pcm.end(), size_t(s * rate), 0.0f); };
  const double lead = uniform(rng, 0.5, 1.5);
  while (rate == 0 || pcm.size() < size_t(seconds * rate)) {
    const auto [plain, ssml] = make_sentence(rng);
    const int wpm = int(uniform(rng, 130, 200)), pitch = int(uniform(rng, 30, 70));
    const Audio said = speak(ssml, wpm, pitch);
    if (rate == 0) {
      rate = out.audio.sample_rate = said.sample_rate;
      silence(lead);
    } else if (said.sample_rate != rate) {
      throw DataError("espeak-ng changed its sample rate between sentences");
    }
    SpokenSentence s;
    s.text = ssml;
    s.start = double(pcm.size()) / rate;
    pcm.insert(pcm.end(), said.samples.begin(), said.samples.end());
    s.end = double(pcm.size()) / rate;
    out.sentences.push_back(s);
    // Pauses: mostly short, sometimes a breath, now and then a long silence (rest poses).
    const double r = uniform(rng, 0, 1);
    silence(r < 0.55 ? uniform(rng, 0.15, 0.5) : r < 0.85 ? uniform(rng, 0.6, 1.4) : uniform(rng, 1.8, 3.5));
  }
  return out;
}

}  // namespace gesturecl::data
