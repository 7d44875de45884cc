// The motion of the synthetic corpus: a procedural upper-body gesture model driven by the speech.
//
// Skeleton (centimetres, y up, facing +z): Hips (root) - Spine - Spine1 - Spine2 - Neck - Head;
// per side Shoulder (clavicle) - Arm - ForeArm - Hand and five fingers of three segments each,
// ending in named tip joints (LeftThumbTip, ..., RightPinkyTip), so configs/joint_maps/
// synthetic.toml maps it onto the 21 model joints.
//
// Timing follows prosody: prosodic peaks (local maxima of energy and pitch found with the
// project's own feature extraction, data/features.hpp) get strokes centred on them, preceded by
// preparations (and now and then a pre-hold), followed by holds; gestures retract or partially
// retract into pauses and rest in silence. Shape does not follow from the speech: each gesture
// draws its handedness (right, left, both), its place in the gesture space, its stroke
// direction, its hand shape, and an amplitude that grows with the peak's prominence but is
// scaled by chance; a quarter of the peaks get no gesture. On top: small idle motion, breathing,
// and head nods with the strokes. The wrists follow minimum-jerk paths between key poses, the
// arms reach them by two-bone IK (elbows down and back), the fingers curl to the hand shape.
//
// The true phases come out as segments with the nine labels of Table 1, covering the take.
#pragma once

#include <random>
#include <vector>

#include "data/bvh.hpp"
#include "data/features.hpp"
#include "data/phases.hpp"

namespace gesturecl::data {

struct ProsodicPeak {
  double time = 0;        // seconds
  double prominence = 0;  // the smoothed z-score sum at the peak (> 0.5)
};

struct SynthMotion {
  BvhMotion bvh;                       // 120 fps
  std::vector<PhaseSegment> phases;    // the whole take, in order
  std::vector<ProsodicPeak> peaks;     // the prosodic peaks found
};

// The skeleton alone (rest pose: arms out to the sides).
BvhMotion synthetic_skeleton();

// Prosodic peaks (seconds) of 16 kHz speech: local maxima of the z-scored sum of frame energy
// (dB) and F0, at least 0.45 s apart, in frames with speech.
// `active` (optional) receives, per 10 ms frame, whether it holds speech (energy within 35 dB of
// the loudest frame).
std::vector<ProsodicPeak> prosodic_peaks(const Audio& speech16k, const config::FeatureConfig& features,
                                         std::vector<bool>* active = nullptr);
// The same peak picking on per-frame energy (dB) and F0 (Hz, 0 unvoiced) that are already
// computed (`gesturecl eval` takes them from a cache's features: F0, and the first MFCC as the
// mean log mel energy): frame i is at time_of_frame0 + i * frame_seconds.
std::vector<ProsodicPeak> prosodic_peaks(const std::vector<double>& energy_db, const std::vector<float>& f0,
                                         double frame_seconds, double time_of_frame0,
                                         std::vector<bool>* active = nullptr);

// The motion for a take of `seconds`, from its 16 kHz speech.
SynthMotion synthesize_motion(const Audio& speech16k, double seconds, std::mt19937_64& rng, double fps = 120.0);

}  // namespace gesturecl::data
