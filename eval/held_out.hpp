// Held-out speech and motion measured as users get them: each held-out sequence (a validation
// segment, or a whole take) goes through the generation path of `gesturecl generate`
// (eval/generate.hpp: one 20 fps stream per recording from a zero state, interpolated to
// 100 fps) and is compared with its real motion at 100 fps and at 20 fps. `gesturecl eval`
// reports this as its output view; training logs a short form of it at every log step
// (Validation below, which `gesturecl train` hands the schedule as its train::GeneratorMeasure),
// so a run can be judged while it trains.
//
// Beside it, eval keeps the window view (5 s windows as training sees them: from a zero state,
// or after the config's warm-up frames of speech): eq. 4's jump between consecutive windows is a
// property of windows, and Validation measures it on the validation windows of offset 0.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "backend/context.hpp"
#include "data/windows.hpp"
#include "nn/networks/generator.hpp"
#include "eval/motion_metrics.hpp"
#include "train/generator_measure.hpp"

namespace gesturecl::eval {

// Whole sequences of prepared takes at 100 fps.
struct HeldOut {
  struct Sequence {
    std::string name;  // "TAKE" or "TAKE@START-END s"
    int take = 0, start = 0, frames = 0;  // 100 fps frames [start, start + frames) of the take
  };
  std::vector<Sequence> sequences;
  std::vector<std::vector<float>> speech;  // per sequence (frames, 27): raw features
  std::vector<std::vector<float>> motion;  // per sequence (frames, 63): real positions, cm
  std::vector<std::vector<int>> labels;    // per sequence (frames): true phase classes, -1 unannotated
  double seconds() const;
};
// The segments of takes (each whole take when `segments` covers it); labels of `classes` (4 or 6).
HeldOut held_out(const std::vector<data::PreparedTake>& takes, const std::vector<data::Segment>& segments, int classes);

// Generated and real motion of every sequence, one Windows (count 1) per sequence, in cm:
// gen20 is the generator's stream, gen100 its interpolation; real20 is the real motion's frames
// 0, 5, 10, ... (the training targets of offset 0) and real100 the real motion over gen100's
// frames.
struct HeldOutMotion {
  std::vector<Windows> real100, gen100, real20, gen20;
};
HeldOutMotion generate_held_out(Context& ctx, nn::Generator& generator, const data::Normalisation& normalisation,
                                const HeldOut& held_out, config::SpeechFrames speech);

// Generated against real motion at one rate (sequences paired by index), each with its unit:
//   wrist_speed_cm_s, wrist_acceleration_cm_s2: means (real, generated) and the Hellinger
//     distance of their histograms (40 bins up to 1.5x the real 99th percentile);
//   wrist_jerk_cm_s3: means; spread_ratio_arms: the arm joints' spread, generated / real;
//   genea: the GENEA numerical evaluation's average jerk and acceleration over all 21 joints,
//     and the mean over joints of the Hellinger distance of per-joint speed histograms.
nlohmann::json compare_kinematics(const std::vector<Windows>& real, const std::vector<Windows>& generated);

// The training-time validation: built once from the dataset's validation segments; measure()
// runs the generator (inference mode; it changes no state and draws no random numbers, so a
// resumed run keeps its bits) and returns
//   {"wrist_speed_cm_s": {"generated", "real"}, "wrist_jerk_cm_s3": {"generated", "real"}}
//   at 100 fps, whole segments through the generation path, and
//   {"window_jump_cm2": {"generated", "real"}}   eq. 4 over consecutive validation windows of
//   offset 0, each generated as in training (the window view).
class Validation : public train::GeneratorMeasure {
 public:
  Validation(const std::vector<data::PreparedTake>& takes, const std::vector<data::Segment>& segments,
             const data::Normalisation& normalisation, const data::WindowOptions& windows);
  bool empty() const { return held_out_.sequences.empty(); }
  nlohmann::json measure(Context& ctx, nn::Generator& generator) const override;
  // "val wrist 24.1/23.0 cm/s jerk 1.3e+04/1.2e+04 jump 3.1/2.4" (generated/real)
  std::string line(const nlohmann::json& measured) const override;

 private:
  HeldOut held_out_;
  data::Normalisation normalisation_;
  data::WindowOptions options_;
  int T_;
  data::Batch windows_;            // the offset-0 validation windows, normalised (T, W, .)
  std::vector<bool> consecutive_;  // window i follows window i - 1
  double real_speed_ = 0, real_jerk_ = 0, real_jump_ = 0;
};

}  // namespace gesturecl::eval
