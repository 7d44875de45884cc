// `gesturecl eval RUN_DIR`: a finished run measured on held-out data, as the paper reports it
// (classifier F1 in Table 2's layout, discriminator accuracies over adversarial training) and
// beyond (train/motion_metrics.hpp): generated vs real motion on the validation windows (or all
// windows), each 5 s window generated from a zero state as in training, compared at 20 fps in cm.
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
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "backend/context.hpp"

namespace gesturecl::train {

struct EvalOptions {
  std::string cache;   // empty: the one the run was trained on (RUN_DIR/dataset.txt)
  bool all = false;    // every window instead of the validation split
};

// The report; `text` receives the tables.
nlohmann::json evaluate_run(Context& ctx, const std::string& run_dir, const EvalOptions& options, std::string& text);

}  // namespace gesturecl::train
