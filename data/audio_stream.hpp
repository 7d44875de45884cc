// Speech that arrives while it is being used (gesturecl generate --stream): a WAV stream, or raw
// PCM at a stated rate, read from standard input ("-"), a pipe or a file, as it comes, mixed to
// mono as read_audio mixes (the mean of the channels) and resampled as resample() does (with
// libsamplerate's SRC_SINC_BEST_QUALITY, here its streaming interface, which carries the
// filter's state from one piece to the next).
//
// A WAV header on a pipe holds no length (or a placeholder: ffmpeg and sox write 0 or
// 0xFFFFFFFF); the stream goes on until its end. libsndfile reads the header (any format it can
// read from a pipe: WAV, AU, CAF, ...); raw PCM needs its rate, encoding and channels.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "data/audio.hpp"

namespace gesturecl::data {

struct RawPcm {
  enum Encoding { S16, S32, F32 };  // little-endian: s16le, s32le, f32le
  Encoding encoding = S16;
  int rate = 16000;
  int channels = 1;
};
// "s16le", "s32le", "f32le"; throws naming what it got.
RawPcm::Encoding raw_encoding(const std::string& name);

class AudioStream {
 public:
  // path "-": standard input. raw: headerless PCM in that layout; none: a header says it.
  // Throws DataError naming the stream on a header it cannot read, a rate or channel count
  // outside what read_audio accepts, or a resampling ratio libsamplerate refuses.
  AudioStream(const std::string& path, const std::optional<RawPcm>& raw, int rate);
  ~AudioStream();
  AudioStream(const AudioStream&) = delete;
  AudioStream& operator=(const AudioStream&) = delete;

  // Waits for up to `frames` frames of the source (fewer at its end), then appends them to out
  // mono at `rate` (what the resampler can give so far). Returns false once the stream has
  // ended and everything is out. Throws naming the stream and the sample on a value that is not
  // finite, or on a read error.
  bool read(size_t frames, std::vector<float>& out);

  int source_rate() const { return source_rate_; }
  int channels() const { return channels_; }
  long source_frames() const { return source_frames_; }  // read so far
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  int rate_ = 0, source_rate_ = 0, channels_ = 0;
  long source_frames_ = 0;
  bool ended_ = false;
  struct Handles;
  std::unique_ptr<Handles> h_;
  std::unique_ptr<Resampler> resampler_;
  std::vector<float> interleaved_, mono_;
};

}  // namespace gesturecl::data
