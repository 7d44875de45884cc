// Gesture-phase annotations (paper §3.2, §4.1): the nine labels of Table 1, read from ANVIL
// (.anvil XML), ELAN (.eaf XML) or a plain TSV (start, end, label; seconds), mapped to the
// classifier's 6 or 4 classes, and turned into per-frame labels.
//
//   label            6 classes          4 classes
//   preparation      0 preparation      0 preparation
//   stroke           1 stroke           1 stroke
//   pre-hold, hold,
//   independent hold,
//   rest hold        2 hold             2 hold
//   partial retract  3 partial retract  3 other
//   retract          4 retract          3 other
//   none             5 none             3 other
//
// Labels are matched ignoring case, quotes and the separators ' ', '-', '_' ("Pre-hold",
// "pre_hold", "prehold"). Frame i (at `fps`) takes the label of the segment covering its centre
// (i + 0.5) / fps, or kUnannotated (-1, which the classifier loss skips).
#pragma once

#include <string>
#include <vector>

#include "data/audio.hpp"  // DataError

namespace gesturecl::data {

enum class Phase {
  Preparation, Stroke, PreHold, Hold, IndependentHold, RestHold, PartialRetract, Retract, None
};
constexpr int kPhaseLabels = 9;
constexpr int kUnannotated = -1;

struct PhaseSegment {
  double start = 0, end = 0;  // seconds
  Phase phase = Phase::None;
  std::string where;          // "file:line" or "file: annotation a12", for errors
};

// `where` names the place in errors.
Phase parse_phase_label(const std::string& label, const std::string& where);
const char* phase_name(Phase p);
// The class of a label in the 6- or 4-class scheme.
int phase_class(Phase p, int classes);

// By extension: .anvil, .eaf, anything else as TSV. tier: the ANVIL track or ELAN tier to read;
// empty picks the only one, or the one whose name contains "phase".
std::vector<PhaseSegment> read_phases(const std::string& path, const std::string& tier = "");

// Per-frame classes for a take of `seconds`. A segment outside the take (beyond a tolerance of
// one frame), with end <= start, or overlapping another by more than one frame is an error
// naming its place.
std::vector<int> frame_labels(const std::vector<PhaseSegment>& segments, int frames, double fps,
                              int classes, double seconds);

}  // namespace gesturecl::data
