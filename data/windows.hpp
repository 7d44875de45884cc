// Training windows from prepared takes (data/dataset.hpp, 100 fps), as paper §3.1 and §4.2
// describe them:
//   - normalisation to zero mean and unit variance per feature, from the training frames only
//     (a feature whose deviation is below 1e-6 gets a deviation of 1);
//   - 20 fps from 5 offsets of the 100 fps data: frame t of offset o is 100 fps frame 5t + o;
//   - windows of T = 100 frames (5 s), consecutive and not overlapping within a take and
//     offset; batches of B consecutive windows of one take and offset, because the continuity
//     penalty compares neighbours in a batch;
//   - the validation split: `count` random segments of `seconds` each, without overlap, from a
//     seed (the paper's 13 x 30 s), drawn from annotated time only (§4.2 takes them out of the
//     226 annotated minutes; a segment never crosses an unannotated frame), or from all frames
//     when no take is annotated at all; a window belongs to validation when it lies inside a
//     segment, to training when it touches none, and to neither otherwise.
#pragma once

#include <cstdint>
#include <vector>

#include "config/features.hpp"
#include "data/dataset.hpp"

namespace gesturecl::config {
struct Config;
}

namespace gesturecl::data {

struct Normalisation {
  std::vector<float> speech_mean, speech_std;  // 27
  std::vector<float> motion_mean, motion_std;  // 63
  // Feature k of a frame to the model's scale and back: what training and generation share.
  float speech(float v, int k) const { return (v - speech_mean[size_t(k)]) / speech_std[size_t(k)]; }
  float motion(float v, int k) const { return (v - motion_mean[size_t(k)]) / motion_std[size_t(k)]; }
  float motion_value(float z, int k) const { return z * motion_std[size_t(k)] + motion_mean[size_t(k)]; }
};

struct Segment {
  int take = 0;
  int start = 0, end = 0;  // 100 fps frames, [start, end)
};

struct WindowOptions {
  int frames = 100;  // T at 20 fps
  int step = 5;      // 100 fps -> 20 fps
  config::SpeechFrames speech;
  int warmup = 0;    // P: 20 fps speech frames before each window for the generator to run over first
};

// The windows of a config: T frames at 20 fps, its speech frames and warm-up.
WindowOptions window_options(const config::Config& config);

// The raw 20 fps speech frame centred on 100 fps frame f of features (frames, S) into out (S).
void speech_frame(const std::vector<float>& features, int frames, int S, int f, config::SpeechFrames how, float* out);

struct Window {
  int take = 0, offset = 0;
  int start = 0;  // first 20 fps frame
};

enum class Split { Train, Validation };

// Random non-overlapping segments, each inside one annotated run of one take (inside one take
// when nothing is annotated); fewer than `count` when the annotated runs are too short, or when
// more would take over half of all frames from training (the caller reports it).
std::vector<Segment> choose_validation(const std::vector<PreparedTake>& takes, int count, double seconds,
                                       std::uint64_t seed);

Normalisation compute_normalisation(const std::vector<PreparedTake>& takes,
                                    const std::vector<Segment>& validation);

// Every window of the split, grouped by (take, offset) in time order.
std::vector<Window> make_windows(const std::vector<PreparedTake>& takes, const std::vector<Segment>& validation,
                                 Split split, const WindowOptions& o = {});

// Batches of B consecutive windows of one take and offset (a shorter run is dropped).
std::vector<std::vector<Window>> make_batches(const std::vector<Window>& windows, int B,
                                              const WindowOptions& o = {});

// A batch as time-major tensors: speech (T, B, 27), motion (T, B, 63), labels (T, B) of the
// given scheme (6 or 4), normalised; with warm-up P > 0 also context (P + T, B, 27): the P
// speech frames before each window, then the window's (frames before the take's first repeat
// its first frame of that offset).
struct Batch {
  int T = 0, B = 0, P = 0;
  std::vector<float> speech, motion, context;
  std::vector<int> labels;
};
Batch fill_batch(const std::vector<Window>& batch, const std::vector<PreparedTake>& takes,
                 const Normalisation& norm, int classes, const WindowOptions& o = {});

// Generation's motion at 100 fps from the one 20 fps stream the model computes (the five
// offsets are training augmentation; interleaving them into an output would jump between five
// independent motions every 10 ms): the uniform Catmull-Rom spline through the stream's frames.
// Frame step * t of the result is frame t of the stream exactly, so the 20 fps and the 100 fps
// output describe the same motion; between two frames the cubic of frames t-1 .. t+2 (the ends
// extended linearly), so the velocity is continuous and each output frame needs one stream
// frame of lookahead. Its kernel is zero at every multiple of 20 Hz and below 0.3 % of its DC
// gain within 2 Hz of one, so the result holds no 20 Hz line. Chosen over linear
// interpolation (velocity steps every 50 ms: on real motion subsampled to 20 fps and
// interpolated back, 4.9x the 100 fps jerk) and a natural cubic spline (0.74x, but each frame
// depends on the whole recording): Catmull-Rom gives 1.01x the speed, 1.05x the acceleration
// and 1.2x the jerk of the real 100 fps motion (docs/generation.md).
// y (T, V) -> (step (T - 1) + 1, V); T = 1 gives the one frame.
std::vector<float> interpolate_stream(const std::vector<float>& y, int T, int V, int step = 5);

// Output frame i of interpolate_stream(y, T, V, step) into out (V values), where frame(k) gives
// stream frame k's V values for k in [i / step - 1, i / step + 2] inside [0, T) (and frames 0,
// 1, T - 2, T - 1 where the ends are extended): what interpolate_stream computes for each frame
// and generate --stream as its frames arrive. T: the stream's frames, or any number above
// i / step + 2 while the end is not known.
template <class Frame>
void interpolate_frame(const Frame& frame, int T, int V, int step, int i, float* out) {
  const int k = i / step, r = i % step;
  if (r == 0) {
    const float* p = frame(k);
    for (int v = 0; v < V; ++v) out[v] = p[v];
    return;
  }
  // Stream frame k, for k in [-1, T]: the ends extended linearly (p[-1] = 2 p[0] - p[1]).
  const auto at = [&](int j, int v) -> double {
    if (j < 0) return 2.0 * frame(0)[v] - frame(1)[v];
    if (j >= T) return 2.0 * frame(T - 1)[v] - frame(T - 2)[v];
    return frame(j)[v];
  };
  const double s = double(r) / step, s2 = s * s, s3 = s2 * s;
  for (int v = 0; v < V; ++v) {
    const double p0 = at(k - 1, v), p1 = at(k, v), p2 = at(k + 1, v), p3 = at(k + 2, v);
    out[v] = float(0.5 * (2 * p1 + (p2 - p0) * s + (2 * p0 - 5 * p1 + 4 * p2 - p3) * s2 + (3 * p1 - p0 - 3 * p2 + p3) * s3));
  }
}

}  // namespace gesturecl::data
