// `gesturecl eval RUN_DIR`: a finished run measured on held-out data, as the paper reports it
// (classifier F1 in Table 2's layout, discriminator accuracies over adversarial training) and
// beyond (eval/motion_metrics.hpp), in two views: the window view, generated vs real motion on
// the validation windows (or all windows), each window generated as in training (from a zero
// state, or after the config's warm-up frames), compared at 20 fps in cm; and the output view,
// each held-out sequence whole (a validation segment, or every take) through generate's own
// path (eval/held_out.hpp: one 20 fps stream from a zero state, interpolated to 100 fps).
//
// The report (JSON, and a text table):
//   classifier       per-class and weighted F1 of the frozen classifier on real motion
//   discriminators   per discriminator: accuracy on real and generated windows, first, last and
//                    mean of the last 10 % of the adversarial steps (from metrics.jsonl)
//   motion           spread ratio per joint and its mean over the 16 arm joints (generated /
//                    real; below 1: damped, §5.2), wrist speed and acceleration histograms and
//                    their Hellinger distances, mean wrist jerk, eq. 4's jump between
//                    consecutive windows (cm^2), eq. 5's finger error (cm^2)
//   phases           the classifier's labels of real and generated motion: share per class,
//                    mean duration, transition matrix, and their distances
//   frechet          the kinematic Fréchet distance: Gaussians fitted to per-frame positions and
//                    velocities of the 16 arm joints (each standardised by the real motion's
//                    deviation), not the learned-encoder FGD
//   output           the output view at 100 and 20 fps: wrist kinematics and their histograms'
//                    Hellinger distances, the arms' spread, the GENEA numerical measures (average
//                    jerk and acceleration over all joints, per-joint speed Hellinger), the 100 /
//                    20 fps speed ratio and the 20 Hz line; beats (beat consistency of motion
//                    beats against the speech's prosodic peaks, stroke onsets on peaks) and the
//                    classifier's phases of real and generated motion against the annotation
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "backend/context.hpp"

namespace gesturecl::eval {

struct EvalOptions {
  std::string cache;   // empty: the one the run was trained on (RUN_DIR/dataset.txt)
  bool all = false;    // every window instead of the validation split
};

// The report; `text` receives the tables.
nlohmann::json evaluate_run(Context& ctx, const std::string& run_dir, const EvalOptions& options, std::string& text);

}  // namespace gesturecl::eval
