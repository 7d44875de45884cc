#include "data/dataset.hpp"
#include "io/text.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

namespace gesturecl::data {

namespace fs = std::filesystem;

namespace {

// The head's median distance from the (locked) hips says whether the map's scale gives cm.
void check_centimetres(const std::vector<float>& joints, const config::JointMap& map, const std::string& path) {
  const int head = config::model_joint("head");
  const size_t frames = joints.size() / (size_t(config::kModelJoints) * 3);
  if (frames == 0) return;
  std::vector<double> d(frames);
  for (size_t f = 0; f < frames; ++f) {
    const float* p = &joints[(f * config::kModelJoints + size_t(head)) * 3];
    d[f] = std::sqrt(double(p[0]) * p[0] + double(p[1]) * p[1] + double(p[2]) * p[2]);
  }
  std::nth_element(d.begin(), d.begin() + long(frames / 2), d.end());
  const double median = d[frames / 2];
  if (median < 20.0 || median > 250.0) {
    std::ostringstream s;
    s << path << ": the head is " << median << " cm from the hips after the joint map '" << map.name << "' ("
      << map.source << ") scales by " << map.scale
      << "; a person's is 40 to 90 cm, so the map's scale does not turn this file's units into centimetres";
    throw DataError(s.str());
  }
}

}  // namespace

int PreparedTake::annotated_frames() const {
  return static_cast<int>(std::count_if(phase6.begin(), phase6.end(), [](int c) { return c >= 0; }));
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// What a file is, by its extension: 'a' audio, 'm' motion, 'p' phase annotation, 0 neither.
char role_of(const std::string& ext) {
  const std::string e = lower(ext);
  if (e == ".wav" || e == ".flac") return 'a';
  if (e == ".bvh" || e == ".fbx") return 'm';
  if (e == ".tsv" || e == ".eaf" || e == ".anvil") return 'p';
  return 0;
}

// The role a sibling folder of the GENEA layouts holds, 0 for any other folder.
char folder_role(const std::string& name) {
  const std::string n = lower(name);
  if (n == "audio" || n == "wav") return 'a';
  if (n == "motion" || n == "bvh") return 'm';
  if (n == "phases" || n == "annotations") return 'p';
  return 0;
}

}  // namespace

std::vector<Take> find_takes(const std::string& dir, std::vector<std::string>* unpaired, std::string* layout) {
  if (!fs::is_directory(dir)) throw DataError(dir + ": not a folder");
  std::map<std::string, Take> by_name;
  const auto add = [&](const fs::path& path, char role) {
    const std::string stem = path.stem().string();
    Take& t = by_name[stem];
    t.name = stem;
    std::string& slot = role == 'a' ? t.audio : role == 'm' ? t.motion : t.annotation;
    if (!slot.empty()) {
      throw DataError(dir + ": take '" + stem + "' has two " +
                      (role == 'a' ? "speech" : role == 'm' ? "motion" : "annotation") + " files, " + slot + " and " +
                      path.string() + "; keep one");
    }
    slot = path.string();
  };
  // Directory order is the file system's: sort, so that which file a refusal names is stable.
  const auto sorted = [](const fs::path& d) {
    std::vector<fs::directory_entry> v{fs::directory_iterator(d), fs::directory_iterator()};
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.path() < b.path(); });
    return v;
  };
  std::vector<std::string> folders;
  for (const fs::directory_entry& e : sorted(dir)) {
    if (e.is_regular_file()) {
      if (const char role = role_of(e.path().extension().string())) add(e.path(), role);
    } else if (e.is_directory()) {
      const char role = folder_role(e.path().filename().string());
      if (!role) continue;
      bool any = false;
      for (const fs::directory_entry& f : sorted(e.path())) {
        if (f.is_regular_file() && role_of(f.path().extension().string()) == role) {
          add(f.path(), role);
          any = true;
        }
      }
      if (any) folders.push_back(e.path().filename().string() + "/");
    }
  }
  if (layout) {
    *layout = folders.empty() ? "" : "takes matched by name across the folders ";
    for (size_t i = 0; i < folders.size(); ++i) *layout += (i ? ", " : "") + folders[i];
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

std::string narrowband_problem(const std::string& path, int source_rate, const config::FeatureConfig& c) {
  const double band = source_rate / 2.0;
  if (band >= c.mel_high) return "";
  // Filters whose centre lies above the recording's band see only resampling's empty spectrum.
  const auto mel = [](double f) { return 2595.0 * std::log10(1.0 + f / 700.0); };
  const double lo = mel(c.mel_low), hi = mel(c.mel_high), top = mel(band);
  int empty = 0;
  for (int m = 0; m < c.mel_filters; ++m)
    empty += lo + (hi - lo) * (m + 1) / (c.mel_filters + 1) > top;
  std::ostringstream s;
  s << path << ": recorded at " << source_rate << " Hz, so it holds nothing above " << band << " Hz; " << empty
    << " of the " << c.mel_filters << " mel filters (up to " << c.mel_high
    << " Hz) lie above that and read only the log floor, so its MFCCs are unlike those of wide-band speech";
  return s.str();
}

PreparedTake prepare_take(const Take& take, const PrepareOptions& o) {
  PreparedTake p;
  p.name = take.name;
  const Audio source = read_audio(take.audio);
  const std::string narrow = narrowband_problem(take.audio, source.sample_rate, o.features);
  if (!narrow.empty()) {
    if (!o.allow_narrowband) throw DataError(narrow + " (set [data] allow_narrowband = true to use it anyway)");
    p.warnings.push_back(narrow);
  }
  const Audio audio = resample(source, o.features.sample_rate);
  const SpeechFeatures f = extract_features(audio, o.features, take.audio);
  p.audio_seconds = audio.seconds();

  ImportOptions io;
  io.lock_root = true;
  io.root = o.joint_map.root;
  MotionClip clip = import_motion(take.motion, io);
  p.motion_seconds = clip.frames / clip.fps;
  hold_leading_frames(clip, o.joint_map.hold_frames, take.motion);
  clip = resample_motion(clip, f.fps);
  const std::vector<float> joints = apply_joint_map(clip, o.joint_map, take.motion);
  check_centimetres(joints, o.joint_map, take.motion);

  if (std::abs(p.audio_seconds - p.motion_seconds) > o.length_tolerance) {
    throw DataError(take.motion + ": the motion lasts " + io::number(p.motion_seconds) + " s, the audio (" +
                    take.audio + ") " + io::number(p.audio_seconds) + " s: more than the tolerance of " +
                    io::number(o.length_tolerance) + " s apart");
  }
  p.frames = std::min(f.frames, clip.frames);
  const int S = f.mfcc + 1;
  p.speech.assign(f.values.begin(), f.values.begin() + long(size_t(p.frames) * S));
  p.motion.assign(joints.begin(), joints.begin() + long(size_t(p.frames) * config::kModelJoints * 3));
  // The last guard before the cache: every reader checks its own output, and this checks what
  // the pipeline made of it (a NaN here would turn the whole dataset's normalisation to null).
  const auto finite = [&](const std::vector<float>& v, int columns, const std::string& file, const char* what) {
    for (size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) {
        throw DataError(file + ": " + what + " " + std::to_string(i % size_t(columns)) + " of frame " +
                        std::to_string(i / size_t(columns)) + " (100 fps) is not finite");
      }
    }
  };
  finite(p.speech, S, take.audio, "speech feature");
  finite(p.motion, config::kModelJoints * 3, take.motion, "motion value");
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
