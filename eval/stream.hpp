// Generation as the speech arrives (`gesturecl generate MODEL - --stream`): the pieces of
// eval/generate.hpp's offline path run on what has arrived so far, and every frame they give is
// the frame offline generation gives for the whole recording, bit for bit:
//   - the features: data::FeatureStream (a frame is final once the samples its MFCC window, its
//     aubio buffer and its F0 cleaning read have arrived);
//   - the 20 fps speech frames: 20 fps frame s (100 fps frame 5s) once the 100 fps frames of its
//     speech window (config speech_window, centred) are final; the window's ends repeat the
//     edge frame at the end of the recording as offline;
//   - the generator: one forward over the 20 fps frames ready in this piece (B = 1, inference),
//     from the GRU state the previous piece left (nn::Generator::final_state), which is the
//     state offline generation has at that frame, as the GRU is the only layer that looks back;
//   - 100 fps: the Catmull-Rom spline of data::interpolate_frame, a frame once the stream frame
//     after the next has come (the last ones, extended at the end, at finish()).
// So a frame waits for lookahead_seconds() of speech after its instant (the feature window),
// plus the time to compute it.
#pragma once

#include <vector>

#include "data/features.hpp"
#include "eval/generate.hpp"

namespace gesturecl::eval {

class GenerationStream {
 public:
  // fps: 100 or 20. source names the speech in errors.
  GenerationStream(Context& ctx, Model& model, int fps, const std::string& source);

  // Samples (mono, at the model's [features] sample_rate) in pieces of any size.
  void push(const float* samples, size_t n);
  // The end of the speech: the last frames.
  void finish();
  // Appends the motion frames final since the last call ((n, 63) positions in cm, frame order)
  // to out; returns n. Throws naming the frame when the generator's output is not finite.
  int take(std::vector<float>& out);

  int frames_out() const { return out_frames_; }  // handed out so far
  double fps() const { return fps_; }
  long samples() const { return features_.samples(); }
  // The most speech after a frame's instant it waits for, in seconds (the model's features:
  // FeatureStream::lookahead_samples, the speech window's half, and at 100 fps the spline's
  // next stream frame).
  double lookahead_seconds() const;

 private:
  void run_generator(bool finished);
  void interpolate(bool finished);

  Context& ctx_;
  Model& model_;
  const int fps_;
  const std::string source_;
  const int S_, V_, half_;  // speech features, motion values, the speech window's half
  data::FeatureStream features_;
  std::vector<float> feats_;    // 100 fps raw features from frame feat_base_ on
  int feat_base_ = 0, feat_count_ = 0;  // feat_count_: final 100 fps frames so far
  int stream_next_ = 0;         // the next 20 fps frame to compute
  std::vector<float> ys_;       // 20 fps frames in cm from ys_base_ on
  int ys_base_ = 0;
  int out_next_ = 0;            // the next output frame (100 fps: interpolated)
  int out_frames_ = 0;
  std::vector<float> out_;      // frames not taken yet
  Buffer<float> state_;         // the GRU state after frame stream_next_ - 1
  bool has_state_ = false, finished_ = false;
};

}  // namespace gesturecl::eval
