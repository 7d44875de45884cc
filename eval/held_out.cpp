#include "eval/held_out.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "config/model_skeleton.hpp"
#include "eval/generate.hpp"

namespace gesturecl::eval {

using nlohmann::json;

namespace {

constexpr int kSpeech = 27, kMotion = 63;

Windows one_window(std::vector<float> x, int frames, double fps) {
  Windows w;
  w.count = 1;
  w.T = frames;
  w.values = kMotion;
  w.fps = fps;
  w.x = std::move(x);
  return w;
}

using Differences = std::vector<double> (*)(const Windows&, int);

// A measure of one joint over every sequence.
std::vector<double> over(const std::vector<Windows>& s, Differences f, int joint) {
  std::vector<double> out;
  for (const Windows& w : s) {
    const std::vector<double> v = f(w, joint);
    out.insert(out.end(), v.begin(), v.end());
  }
  return out;
}

std::vector<double> wrists(const std::vector<Windows>& s, Differences f) {
  std::vector<double> v = over(s, f, config::model_joint("left_wrist"));
  const std::vector<double> r = over(s, f, config::model_joint("right_wrist"));
  v.insert(v.end(), r.begin(), r.end());
  return v;
}

double histogram_distance(const std::vector<double>& real, const std::vector<double>& gen) {
  const double top = histogram_top(real);
  return hellinger(histogram(real, kHistogramBins, top), histogram(gen, kHistogramBins, top));
}

// Every frame of every sequence as one window (for spreads, which ignore time).
Windows pooled(const std::vector<Windows>& s) {
  Windows w;
  w.count = 1;
  w.values = kMotion;
  for (const Windows& q : s) {
    w.x.insert(w.x.end(), q.x.begin(), q.x.end());
    w.T += q.count * q.T;
    w.fps = q.fps;
  }
  return w;
}

}  // namespace

double HeldOut::seconds() const {
  long frames = 0;
  for (const Sequence& s : sequences) frames += s.frames;
  return double(frames) / 100.0;
}

HeldOut held_out(const std::vector<data::PreparedTake>& takes, const std::vector<data::Segment>& segments, int classes) {
  HeldOut h;
  for (const data::Segment& seg : segments) {
    const data::PreparedTake& take = takes.at(size_t(seg.take));
    const int start = std::max(0, seg.start), end = std::min(take.frames, seg.end);
    if (end - start < 5) continue;
    HeldOut::Sequence s;
    s.take = seg.take;
    s.start = start;
    s.frames = end - start;
    std::ostringstream name;
    name << take.name;
    if (start != 0 || end != take.frames) name << std::fixed << std::setprecision(2) << "@" << start / 100.0 << "-" << end / 100.0 << " s";
    s.name = name.str();
    h.sequences.push_back(s);
    h.speech.emplace_back(take.speech.begin() + long(size_t(start) * kSpeech), take.speech.begin() + long(size_t(end) * kSpeech));
    h.motion.emplace_back(take.motion.begin() + long(size_t(start) * kMotion), take.motion.begin() + long(size_t(end) * kMotion));
    const std::vector<int>& labels = classes == 6 ? take.phase6 : take.phase4;
    std::vector<int> l(size_t(end - start), data::kUnannotated);
    for (int f = start; f < end && size_t(f) < labels.size(); ++f) l[size_t(f - start)] = labels[size_t(f)];
    h.labels.push_back(std::move(l));
  }
  return h;
}

HeldOutMotion generate_held_out(Context& ctx, nn::Generator& generator, const data::Normalisation& z, const HeldOut& h,
                                config::SpeechFrames speech) {
  HeldOutMotion m;
  // In batches of 16 sequences (long takes at B = 16 stay within a few hundred MiB).
  const size_t chunk = 16;
  for (size_t first = 0; first < h.sequences.size(); first += chunk) {
    std::vector<const std::vector<float>*> features;
    for (size_t i = first; i < std::min(h.sequences.size(), first + chunk); ++i) features.push_back(&h.speech[i]);
    std::vector<std::vector<float>> streams = generate_streams(ctx, generator, z, features, speech);
    for (size_t k = 0; k < streams.size(); ++k) {
      const std::vector<float>& real = h.motion[first + k];
      const int T = int(streams[k].size() / kMotion), n = 5 * (T - 1) + 1;
      std::vector<float> r20(size_t(T) * kMotion);
      for (int t = 0; t < T; ++t)
        std::copy(real.begin() + long(size_t(5 * t) * kMotion), real.begin() + long(size_t(5 * t + 1) * kMotion),
                  r20.begin() + long(size_t(t) * kMotion));
      m.gen100.push_back(one_window(data::interpolate_stream(streams[k], T, kMotion), n, 100.0));
      m.real100.push_back(one_window(std::vector<float>(real.begin(), real.begin() + long(size_t(n) * kMotion)), n, 100.0));
      m.gen20.push_back(one_window(std::move(streams[k]), T, 20.0));
      m.real20.push_back(one_window(std::move(r20), T, 20.0));
    }
  }
  return m;
}

json compare_kinematics(const std::vector<Windows>& real, const std::vector<Windows>& gen) {
  const std::vector<double> vr = wrists(real, joint_speeds), vg = wrists(gen, joint_speeds);
  const std::vector<double> ar = wrists(real, joint_accelerations), ag = wrists(gen, joint_accelerations);
  const std::vector<double> jr = wrists(real, joint_jerks), jg = wrists(gen, joint_jerks);
  const std::vector<double> sr = joint_spread(pooled(real)), sg = joint_spread(pooled(gen));
  double arms = 0;
  for (int j : config::arm_joints()) arms += (sr[size_t(j)] > 0 ? sg[size_t(j)] / sr[size_t(j)] : 0.0) / config::kArmJoints;
  // GENEA: every joint.
  double acc_r = 0, acc_g = 0, jerk_r = 0, jerk_g = 0, speed_h = 0;
  for (int j = 0; j < config::kModelJoints; ++j) {
    acc_r += mean_of(over(real, joint_accelerations, j)) / config::kModelJoints;
    acc_g += mean_of(over(gen, joint_accelerations, j)) / config::kModelJoints;
    jerk_r += mean_of(over(real, joint_jerks, j)) / config::kModelJoints;
    jerk_g += mean_of(over(gen, joint_jerks, j)) / config::kModelJoints;
    speed_h += histogram_distance(over(real, joint_speeds, j), over(gen, joint_speeds, j)) / config::kModelJoints;
  }
  return {{"fps", real.empty() ? 0.0 : real[0].fps},
          {"wrist_speed_cm_s", {{"real", mean_of(vr)}, {"generated", mean_of(vg)}, {"hellinger", histogram_distance(vr, vg)}}},
          {"wrist_acceleration_cm_s2", {{"real", mean_of(ar)}, {"generated", mean_of(ag)}, {"hellinger", histogram_distance(ar, ag)}}},
          {"wrist_jerk_cm_s3", {{"real", mean_of(jr)}, {"generated", mean_of(jg)}}},
          {"spread_ratio_arms", arms},
          {"genea",
           {{"acceleration_cm_s2", {{"real", acc_r}, {"generated", acc_g}}},
            {"jerk_cm_s3", {{"real", jerk_r}, {"generated", jerk_g}}},
            {"speed_hellinger", speed_h}}}};
}

Validation::Validation(const std::vector<data::PreparedTake>& takes, const std::vector<data::Segment>& segments,
                       const data::Normalisation& z, const data::WindowOptions& o)
    : held_out_(held_out(takes, segments, 4)), normalisation_(z), options_(o), T_(o.frames) {
  const int T = T_;
  std::vector<data::Window> windows;
  for (const data::Window& w : data::make_windows(takes, segments, data::Split::Validation, o))
    if (w.offset == 0) windows.push_back(w);
  for (size_t i = 0; i < windows.size(); ++i) {
    const data::Window& w = windows[i];
    consecutive_.push_back(i > 0 && windows[i - 1].take == w.take && windows[i - 1].start + T == w.start);
  }
  if (!windows.empty()) windows_ = data::fill_batch(windows, takes, z, 4, o);
  // The real side once.
  std::vector<Windows> real100;
  for (size_t i = 0; i < held_out_.sequences.size(); ++i) {
    const int frames = held_out_.sequences[i].frames, T20 = stream_frames(frames), n = 5 * (T20 - 1) + 1;
    real100.push_back(one_window(
        std::vector<float>(held_out_.motion[i].begin(), held_out_.motion[i].begin() + long(size_t(n) * kMotion)), n, 100.0));
  }
  real_speed_ = mean_of(wrists(real100, joint_speeds));
  real_jerk_ = mean_of(wrists(real100, joint_jerks));
  if (windows_.B > 0) {
    Windows w;
    w.count = windows_.B;
    w.T = T;
    w.values = kMotion;
    w.x.resize(windows_.motion.size());
    for (int b = 0; b < windows_.B; ++b)
      for (int t = 0; t < T; ++t)
        for (int v = 0; v < kMotion; ++v)
          w.x[(size_t(b) * T + t) * kMotion + v] = z.motion_value(windows_.motion[(size_t(t) * windows_.B + b) * kMotion + v], v);
    real_jump_ = continuity_jump(w, consecutive_);
  }
}

json Validation::measure(Context& ctx, nn::Generator& g) const {
  const HeldOutMotion m = generate_held_out(ctx, g, normalisation_, held_out_, options_.speech);
  const auto pair = [](double generated, double real) { return json{{"generated", generated}, {"real", real}}; };
  json out = {{"wrist_speed_cm_s", pair(mean_of(wrists(m.gen100, joint_speeds)), real_speed_)},
              {"wrist_jerk_cm_s3", pair(mean_of(wrists(m.gen100, joint_jerks)), real_jerk_)}};
  if (windows_.B > 0) {
    const int B = windows_.B;
    g.forward(Buffer<float>(ctx, windows_.P > 0 ? windows_.context : windows_.speech), T_, B, false, {}, windows_.P);
    const std::vector<float> y = g.output().download();
    Windows w;
    w.count = B;
    w.T = T_;
    w.values = kMotion;
    w.x.resize(y.size());
    for (int b = 0; b < B; ++b)
      for (int t = 0; t < T_; ++t)
        for (int v = 0; v < kMotion; ++v)
          w.x[(size_t(b) * T_ + t) * kMotion + v] = normalisation_.motion_value(y[(size_t(t) * B + b) * kMotion + v], v);
    out["window_jump_cm2"] = pair(continuity_jump(w, consecutive_), real_jump_);
  }
  return out;
}

std::string Validation::line(const json& m) const {
  std::ostringstream o;
  const auto gen = [&](const char* key) { return m[key]["generated"].get<double>(); };
  const auto real = [&](const char* key) { return m[key]["real"].get<double>(); };
  o << std::fixed << std::setprecision(1) << "val wrist " << gen("wrist_speed_cm_s") << "/" << real("wrist_speed_cm_s")
    << " cm/s  jerk " << std::setprecision(0) << gen("wrist_jerk_cm_s3") << "/" << real("wrist_jerk_cm_s3");
  if (m.contains("window_jump_cm2")) {
    o << std::setprecision(1) << "  jump " << gen("window_jump_cm2") << "/" << real("window_jump_cm2") << " cm^2";
  }
  return o.str();
}

}  // namespace gesturecl::eval
