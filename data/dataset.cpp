#include "data/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

namespace gesturecl::data {

namespace fs = std::filesystem;

int PreparedTake::annotated_frames() const {
  return static_cast<int>(std::count_if(phase6.begin(), phase6.end(), [](int c) { return c >= 0; }));
}

std::vector<Take> find_takes(const std::string& dir, std::vector<std::string>* unpaired) {
  if (!fs::is_directory(dir)) throw DataError(dir + ": not a folder");
  std::map<std::string, Take> by_name;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = e.path().extension().string(), stem = e.path().stem().string();
    Take& t = by_name[stem];
    t.name = stem;
    const std::string path = e.path().string();
    if (ext == ".wav" || ext == ".flac") t.audio = path;
    else if (ext == ".bvh" || ext == ".fbx") t.motion = path;
    else if (ext == ".tsv" || ext == ".eaf" || ext == ".anvil") t.annotation = path;
  }
  std::vector<Take> takes;
  for (auto& [name, t] : by_name) {
    if (!t.audio.empty() && !t.motion.empty()) {
      takes.push_back(t);
    } else if (unpaired && (!t.audio.empty() || !t.motion.empty() || !t.annotation.empty())) {
      unpaired->push_back(name + ": " + (t.audio.empty() ? "no audio (.wav, .flac)" : "no motion (.bvh, .fbx)"));
    }
  }
  return takes;
}

PreparedTake prepare_take(const Take& take, const PrepareOptions& o) {
  PreparedTake p;
  p.name = take.name;
  const Audio audio = load_speech(take.audio, o.features.sample_rate);
  const SpeechFeatures f = extract_features(audio, o.features, take.audio);
  p.audio_seconds = audio.seconds();

  ImportOptions io;
  io.lock_root = true;
  io.root = o.joint_map.root;
  MotionClip clip = import_motion(take.motion, io);
  p.motion_seconds = clip.frames / clip.fps;
  clip = resample_motion(clip, f.fps);
  const std::vector<float> joints = apply_joint_map(clip, o.joint_map, take.motion);

  if (std::abs(p.audio_seconds - p.motion_seconds) > o.length_tolerance) {
    throw DataError(take.motion + ": the motion lasts " + std::to_string(p.motion_seconds) + " s, the audio (" +
                    take.audio + ") " + std::to_string(p.audio_seconds) + " s: more than the tolerance of " +
                    std::to_string(o.length_tolerance) + " s apart");
  }
  p.frames = std::min(f.frames, clip.frames);
  const int S = f.mfcc + 1;
  p.speech.assign(f.values.begin(), f.values.begin() + long(size_t(p.frames) * S));
  p.motion.assign(joints.begin(), joints.begin() + long(size_t(p.frames) * kModelJoints * 3));
  p.phase6.assign(size_t(p.frames), kUnannotated);
  p.phase4.assign(size_t(p.frames), kUnannotated);
  if (!take.annotation.empty()) {
    const std::vector<PhaseSegment> segments = read_phases(take.annotation, o.annotation_tier);
    const double seconds = std::max(p.audio_seconds, p.motion_seconds);
    p.phase6 = frame_labels(segments, p.frames, f.fps, 6, seconds);
    p.phase4 = frame_labels(segments, p.frames, f.fps, 4, seconds);
  }
  return p;
}

}  // namespace gesturecl::data
