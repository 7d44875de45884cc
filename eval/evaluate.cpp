#include "eval/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "config/model_skeleton.hpp"
#include "data/phases.hpp"
#include "data/synth/synth_motion.hpp"
#include "nn/checkpoint.hpp"
#include "train/batches.hpp"
#include "data/dataset_cache.hpp"
#include "eval/held_out.hpp"
#include "train/metrics.hpp"
#include "eval/motion_metrics.hpp"
#include "train/steps.hpp"

namespace gesturecl::eval {

// A run is measured with training's own pieces: its batches and steps (the window view), the
// generation path it validates with (held_out) and its measures.
using namespace gesturecl::train;

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// (T, B, 63) time-major, normalised -> windows (B, T, 63) in cm, appended.
void append_windows(Windows& w, const std::vector<float>& x, int T, int B, const data::Normalisation& z) {
  const int V = 63;
  for (int b = 0; b < B; ++b) {
    for (int t = 0; t < T; ++t)
      for (int v = 0; v < V; ++v) w.x.push_back(z.motion_value(x[(size_t(t) * B + b) * V + v], v));
    ++w.count;
  }
}

// Per frame, the most probable class of probabilities (T, B, C), as (B, T).
void append_labels(std::vector<int>& out, const std::vector<float>& p, int T, int B, int C) {
  for (int b = 0; b < B; ++b)
    for (int t = 0; t < T; ++t) {
      const float* row = &p[(size_t(t) * B + b) * C];
      out.push_back(int(std::max_element(row, row + C) - row));
    }
}

json accuracy_summary(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  const size_t tail = std::max<size_t>(1, v.size() / 10);
  double s = 0;
  for (size_t i = v.size() - tail; i < v.size(); ++i) s += v[i];
  return {{"first", v.front()}, {"last", v.back()}, {"mean_last_10_percent", s / double(tail)}};
}

json discriminators(const std::string& run_dir) {
  std::ifstream in(fs::path(run_dir) / "metrics.jsonl");
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> acc;
  for (std::string line; std::getline(in, line);) {
    json j;
    try {
      j = json::parse(line);
    } catch (const json::exception&) {
      continue;  // a line cut by a kill
    }
    if (j.value("stage", "") != "adversarial" || j.contains("summary")) continue;
    for (int k = 0; k < kAdversaries; ++k) {
      const std::string name = adversary_name(Adversary(k));
      if (!j.contains(name)) continue;
      acc[name].first.push_back(j[name].at("acc_real").get<double>());
      acc[name].second.push_back(j[name].at("acc_fake").get<double>());
    }
  }
  json out = json::object();
  for (const auto& [name, v] : acc) out[name] = {{"real", accuracy_summary(v.first)}, {"generated", accuracy_summary(v.second)}};
  return out;
}

// The frozen classifier's labels of a whole 20 fps sequence (T20, 63) in cm, in consecutive
// windows of T frames from a zero state as the classifier was trained; the frames after the
// last whole window get -1.
std::vector<int> classify_sequence(Context& ctx, Steps& steps, const std::vector<float>& motion20, int T20,
                                   const std::vector<float>& speech100, const data::Normalisation& z, int T,
                                   config::SpeechFrames speech_frames, int C) {
  std::vector<int> labels(size_t(T20), -1);
  const int W = T20 / T, S = 27, V = 63, frames100 = int(speech100.size() / S);
  if (W == 0) return labels;
  data::Batch host;
  host.T = T;
  host.B = W;
  host.speech.resize(size_t(T) * W * S);
  host.motion.resize(size_t(T) * W * V);
  host.labels.assign(size_t(T) * W, -1);
  float frame[27];
  for (int w = 0; w < W; ++w)
    for (int t = 0; t < T; ++t) {
      const int f = w * T + t;
      const size_t row = size_t(t) * W + w;
      data::speech_frame(speech100, frames100, S, std::min(5 * f, frames100 - 1), speech_frames, frame);
      for (int k = 0; k < S; ++k) host.speech[row * S + k] = z.speech(frame[k], k);
      for (int v = 0; v < V; ++v) host.motion[row * V + v] = z.motion(motion20[size_t(f) * V + v], v);
    }
  DeviceBatch b(ctx);
  b.upload(ctx, host);
  const std::vector<float> p = steps.classify(b.motion, b).download();
  for (int w = 0; w < W; ++w)
    for (int t = 0; t < T; ++t) {
      const float* row = &p[(size_t(t) * W + w) * C];
      labels[size_t(w * T + t)] = int(std::max_element(row, row + C) - row);
    }
  return labels;
}

json structure_json(const PhaseStructure& p) {
  return {{"share", p.share}, {"mean_seconds", p.mean_seconds}, {"transitions", p.transitions}};
}

}  // namespace

json evaluate_run(Context& ctx, const std::string& run_dir, const EvalOptions& o, std::string& text) {
  const std::string model = (fs::path(run_dir) / "model.safetensors").string();
  if (!fs::exists(model)) throw std::runtime_error(model + ": missing (has the run finished?)");
  const nn::CheckpointInfo info = nn::read_checkpoint_info(model);
  const config::Config config = config::parse_config(info.config, model + " (its config)");
  std::string cache_dir = o.cache;
  if (cache_dir.empty()) {
    std::ifstream in(fs::path(run_dir) / "dataset.txt");
    std::getline(in, cache_dir);
    if (cache_dir.empty()) throw std::runtime_error(run_dir + ": does not say which dataset it was trained on; pass --data CACHE");
  }
  data::DatasetCache cache = data::read_cache(cache_dir);
  // The model's normalisation is the one it was trained with.
  cache.normalisation = data::parse_normalisation(info.normalisation, model);
  std::vector<data::Segment> segments = cache.validation;
  if (o.all) {
    segments.clear();
    for (size_t t = 0; t < cache.takes.size(); ++t) segments.push_back({int(t), 0, cache.takes[t].frames});
  }
  const int T = config.networks.frames, B = config.train.batch;
  const BatchList batches = validation_batches(cache.takes, segments, B, T);
  if (batches.empty()) throw std::runtime_error(cache_dir + ": no " + std::to_string(T) + "-frame window in the " +
                                                (o.all ? "takes" : "validation split"));

  nn::Networks nets(ctx, config.networks);
  // A model trained without phase annotations (or --without phase) has no classifier: its
  // measures of phases are left out of the report.
  const bool classified =
      std::find(info.networks.begin(), info.networks.end(), "phase_classifier") != info.networks.end();
  if (classified) nn::load_checkpoint(model, {&nets.generator, &nets.phase_classifier});
  else nn::load_checkpoint(model, {&nets.generator});
  Steps steps(ctx, nets, config, cache.normalisation);
  const int C = nets.phase_classifier.classes();
  Confusion conf(C);
  Windows real, gen;
  real.T = gen.T = T;
  real.values = gen.values = 63;
  std::vector<int> real_labels, gen_labels;
  std::vector<bool> consecutive;
  const data::WindowOptions wo = data::window_options(config);
  DeviceBatch b(ctx);
  const data::Window* prev = nullptr;
  for (const auto& windows : batches) {
    const data::Batch host = data::fill_batch(windows, cache.takes, cache.normalisation, C, wo);
    b.upload(ctx, host);
    const int Bn = int(windows.size());
    steps.generate(nets.generator, b, {}, false);
    const std::vector<float> y = steps.generated().download();
    append_windows(real, host.motion, T, Bn, cache.normalisation);
    append_windows(gen, y, T, Bn, cache.normalisation);
    if (classified) {
      const std::vector<float> pr = steps.classify(b.motion, b).download();
      for (size_t r = 0; r < host.labels.size(); ++r) {
        const float* row = &pr[r * size_t(C)];
        conf.add(int(std::max_element(row, row + C) - row), host.labels[r]);
      }
      append_labels(real_labels, pr, T, Bn, C);
      append_labels(gen_labels, steps.classify(steps.generated(), b).download(), T, Bn, C);
    }
    for (const data::Window& w : windows) {
      consecutive.push_back(prev && prev->take == w.take && prev->offset == w.offset && prev->start + T == w.start);
      prev = &w;
    }
  }

  json report;
  report["run"] = run_dir;
  report["dataset"] = cache_dir;
  report["split"] = o.all ? "all" : "validation";
  report["windows"] = real.count;
  report["window_seconds"] = real.count * T / 20.0;  // summed over the 5 offsets' windows
  // Classifier (Table 2).
  if (classified) {
    json cls = {{"classes", C}, {"weighted_f1", conf.weighted_f1()}, {"accuracy", conf.accuracy()}, {"frames", conf.total()}};
    for (int c = 0; c < C; ++c) cls["per_class"].push_back({{"f1", conf.f1(c)}, {"support", conf.support(c)}});
    report["classifier"] = cls;
  }
  report["discriminators"] = discriminators(run_dir);
  // Motion.
  const std::vector<double> sr = joint_spread(real), sg = joint_spread(gen);
  std::vector<double> ratio(sr.size());
  double arm_ratio = 0;
  for (size_t j = 0; j < sr.size(); ++j) ratio[j] = sr[j] > 0 ? sg[j] / sr[j] : 0.0;
  for (int j : config::arm_joints()) arm_ratio += ratio[size_t(j)] / config::kArmJoints;
  const int lw = config::model_joint("left_wrist"), rw = config::model_joint("right_wrist");
  const auto both = [&](const Windows& w, std::vector<double> (*f)(const Windows&, int)) {
    std::vector<double> v = f(w, lw), r = f(w, rw);
    v.insert(v.end(), r.begin(), r.end());
    return v;
  };
  const auto histograms = [&](const std::vector<double>& r, const std::vector<double>& g) {
    const double top = histogram_top(r);
    const std::vector<double> hr = histogram(r, kHistogramBins, top), hg = histogram(g, kHistogramBins, top);
    return json{{"top", top}, {"bins", kHistogramBins}, {"real", hr}, {"generated", hg}, {"hellinger", hellinger(hr, hg)}};
  };
  const std::vector<double> vr = both(real, joint_speeds), vg = both(gen, joint_speeds);
  const std::vector<double> ar = both(real, joint_accelerations), ag = both(gen, joint_accelerations);
  const std::vector<double> jr = both(real, joint_jerks), jg = both(gen, joint_jerks);
  report["motion"] = {{"spread_real_cm", sr},
                      {"spread_generated_cm", sg},
                      {"spread_ratio", ratio},
                      {"spread_ratio_arms", arm_ratio},
                      {"wrist_speed_cm_s", histograms(vr, vg)},
                      {"wrist_acceleration_cm_s2", histograms(ar, ag)},
                      {"wrist_speed_mean_cm_s", {{"real", mean_of(vr)}, {"generated", mean_of(vg)}}},
                      {"wrist_jerk_mean_cm_s3", {{"real", mean_of(jr)}, {"generated", mean_of(jg)}}},
                      {"window_jump_cm2", {{"real", continuity_jump(real, consecutive)},
                                           {"generated", continuity_jump(gen, consecutive)}}},
                      {"finger_error_cm2", finger_error(gen, real, config.skeleton.finger_pairs)}};
  if (classified) {
    const PhaseStructure pr = phase_structure(real_labels, real.count, T, C, 20.0),
                         pg = phase_structure(gen_labels, gen.count, T, C, 20.0);
    report["phases"] = {{"real", structure_json(pr)},
                        {"generated", structure_json(pg)},
                        {"share_distance", share_distance(pr, pg)},
                        {"transition_distance", transition_distance(pr, pg)}};
  }
  std::vector<double> fr, fg;
  int d = 0;
  kinematic_features(real, gen, config::arm_joints(), fr, fg, d);
  report["frechet"] = {{"features", "positions and velocities of the 16 arm joints, standardised by the real motion"},
                       {"dims", d},
                       {"distance", frechet_distance(fr, fg, d)}};

  // The output view: whole held-out sequences through generate's path, at 100 and 20 fps.
  const HeldOut held = held_out(cache.takes, segments, C);
  const HeldOutMotion om = generate_held_out(ctx, nets.generator, cache.normalisation, held, config.speech_frames);
  const auto line_20hz = [](const std::vector<Windows>& s) {
    double sum = 0;
    int n = 0;
    for (const Windows& w : s)
      for (const char* j : {"left_wrist", "right_wrist"}) {
        if (w.T < 101) continue;
        sum += spectral_line(w, config::model_joint(j), 20.0);
        ++n;
      }
    return n ? sum / n : 0.0;
  };
  {
    json out = {{"sequences", held.sequences.size()},
                {"seconds", held.seconds()},
                {"at_100fps", compare_kinematics(om.real100, om.gen100)},
                {"at_20fps", compare_kinematics(om.real20, om.gen20)},
                {"line_20hz", {{"real", line_20hz(om.real100)}, {"generated", line_20hz(om.gen100)}}}};
    const double g100 = out["at_100fps"]["wrist_speed_cm_s"]["generated"].get<double>(),
                 g20 = out["at_20fps"]["wrist_speed_cm_s"]["generated"].get<double>();
    out["speed_ratio_100_to_20"] = g20 > 0 ? g100 / g20 : 0.0;
    for (const HeldOut::Sequence& q : held.sequences) out["names"].push_back(q.name);

    // Beats and phases against what the speech and the takes' annotations say.
    const int stroke = data::phase_class(data::Phase::Stroke, C), lw = config::model_joint("left_wrist"),
              rw = config::model_joint("right_wrist");
    const double sigma = 0.1;
    double bc_real = 0, bc_gen = 0, st_true = 0, st_real = 0, st_gen = 0, seconds = 0;
    long n_real = 0, n_gen = 0, n_true = 0, n_sreal = 0, n_sgen = 0, n_peaks = 0;
    Confusion agree_real(C), agree_gen(C);
    std::vector<int> true20_all, real20_all, gen20_all;
    const auto add_score = [&](const std::vector<double>& beats, const std::vector<double>& peaks, double& sum, long& n) {
      sum += beat_consistency(beats, peaks, sigma) * double(beats.size());
      n += long(beats.size());
    };
    for (size_t i = 0; i < held.sequences.size(); ++i) {
      const std::vector<float>& sp = held.speech[i];
      const int frames = int(sp.size() / 27), M = config.features.mel_filters;
      std::vector<double> energy(static_cast<size_t>(frames));
      std::vector<float> f0(static_cast<size_t>(frames));
      for (int f = 0; f < frames; ++f) {
        energy[size_t(f)] = 10.0 / std::log(10.0) * sp[size_t(f) * 27] / std::sqrt(double(M));
        f0[size_t(f)] = sp[size_t(f) * 27 + 26];
      }
      std::vector<double> peaks;
      for (const data::ProsodicPeak& p : data::prosodic_peaks(energy, f0, 0.01, 0.0)) peaks.push_back(p.time);
      n_peaks += long(peaks.size());
      seconds += frames / 100.0;
      add_score(speed_minima(om.real100[i], 0, lw, rw), peaks, bc_real, n_real);
      add_score(speed_minima(om.gen100[i], 0, lw, rw), peaks, bc_gen, n_gen);
      // Stroke onsets: the annotation's (100 fps), and the classifier's of real and generated motion.
      add_score(label_onsets(held.labels[i], stroke, 100.0), peaks, st_true, n_true);
      if (!classified) continue;
      const int T20 = om.gen20[i].T;
      const std::vector<int> lr = classify_sequence(ctx, steps, om.real20[i].x, T20, sp, cache.normalisation, T,
                                                    config.speech_frames, C);
      const std::vector<int> lg = classify_sequence(ctx, steps, om.gen20[i].x, T20, sp, cache.normalisation, T,
                                                    config.speech_frames, C);
      add_score(label_onsets(lr, stroke, 20.0), peaks, st_real, n_sreal);
      add_score(label_onsets(lg, stroke, 20.0), peaks, st_gen, n_sgen);
      for (int t = 0; t < T20; ++t) {
        const int truth = held.labels[i][size_t(5 * t)];
        if (truth < 0 || lr[size_t(t)] < 0) continue;
        agree_real.add(lr[size_t(t)], truth);
        agree_gen.add(lg[size_t(t)], truth);
        true20_all.push_back(truth);
        real20_all.push_back(lr[size_t(t)]);
        gen20_all.push_back(lg[size_t(t)]);
      }
    }
    const auto ratio = [](double s, long n) { return n ? s / double(n) : 0.0; };
    out["beats"] = {{"sigma_s", sigma},
                    {"prosodic_peaks_per_s", seconds > 0 ? double(n_peaks) / seconds : 0.0},
                    {"beat_consistency", {{"real", ratio(bc_real, n_real)}, {"generated", ratio(bc_gen, n_gen)}}},
                    {"motion_beats_per_s", {{"real", n_real / std::max(seconds, 1e-9)}, {"generated", n_gen / std::max(seconds, 1e-9)}}},
                    {"stroke_onsets_on_peaks", {{"annotated", ratio(st_true, n_true)}, {"real", ratio(st_real, n_sreal)},
                                                {"generated", ratio(st_gen, n_sgen)}}},
                    {"strokes_per_s", {{"annotated", n_true / std::max(seconds, 1e-9)}, {"real", n_sreal / std::max(seconds, 1e-9)},
                                       {"generated", n_sgen / std::max(seconds, 1e-9)}}}};
    if (!classified) {
      // Strokes of real and generated motion are the classifier's: only the annotation's remain.
      for (const char* key : {"stroke_onsets_on_peaks", "strokes_per_s"}) {
        out["beats"][key].erase("real");
        out["beats"][key].erase("generated");
      }
    }
    const int n20 = int(true20_all.size());
    const PhaseStructure ps_true = phase_structure(true20_all, 1, n20, C, 20.0),
                         ps_real = phase_structure(real20_all, 1, n20, C, 20.0),
                         ps_gen = phase_structure(gen20_all, 1, n20, C, 20.0);
    if (classified) out["phases_vs_annotation"] = {
        {"frames", n20},
        {"weighted_f1", {{"real", agree_real.weighted_f1()}, {"generated", agree_gen.weighted_f1()}}},
        {"share_distance", {{"real", share_distance(ps_true, ps_real)}, {"generated", share_distance(ps_true, ps_gen)}}},
        {"transition_distance", {{"real", transition_distance(ps_true, ps_real)}, {"generated", transition_distance(ps_true, ps_gen)}}},
        {"share", {{"annotated", ps_true.share}, {"real", ps_real.share}, {"generated", ps_gen.share}}}};
    report["output"] = out;
  }

  // The tables.
  std::ostringstream t;
  t << std::fixed << std::setprecision(3);
  t << "eval: " << run_dir << " on " << report["split"].get<std::string>() << " windows of " << cache_dir << ": "
    << real.count << " windows of " << T << " frames at 20 fps from the 5 offsets (" << std::setprecision(1)
    << report["window_seconds"].get<double>() << " s of windows)\n" << std::setprecision(3);
  if (classified) t << "classifier on real motion (Table 2's layout):\n" << f1_table(conf);
  else t << "classifier: none in the model (trained without phase annotations or with --without phase)\n";
  t << "discriminators over adversarial training (accuracy on real / generated: first, last, mean of the last 10 %):\n";
  for (auto& [name, v] : report["discriminators"].items()) {
    const auto& r = v["real"];
    const auto& g = v["generated"];
    t << "  " << std::left << std::setw(13) << name << std::right << r["first"].get<double>() << " / "
      << g["first"].get<double>() << "   " << r["last"].get<double>() << " / " << g["last"].get<double>() << "   "
      << r["mean_last_10_percent"].get<double>() << " / " << g["mean_last_10_percent"].get<double>() << "\n";
  }
  if (report["discriminators"].empty()) t << "  (no adversarial steps in metrics.jsonl)\n";
  const json& m = report["motion"];
  t << "generated vs real motion:\n"
    << "  spread ratio, 16 arm joints (generated / real)   " << arm_ratio << "\n"
    << "  wrist speed, mean (cm/s)                          " << mean_of(vg) << " vs " << mean_of(vr)
    << ", Hellinger " << m["wrist_speed_cm_s"]["hellinger"].get<double>() << "\n"
    << "  wrist acceleration Hellinger                      " << m["wrist_acceleration_cm_s2"]["hellinger"].get<double>()
    << "\n"
    << "  wrist jerk, mean (cm/s^3)                         " << std::setprecision(0) << mean_of(jg) << " vs " << mean_of(jr)
    << std::setprecision(3) << "\n"
    << "  jump between consecutive windows, eq. 4 (cm^2)    " << m["window_jump_cm2"]["generated"].get<double>()
    << " vs " << m["window_jump_cm2"]["real"].get<double>() << "\n"
    << "  finger error, eq. 5 (cm^2)                        " << m["finger_error_cm2"].get<double>() << "\n";
  if (classified) {
    t << "  phase shares: distance " << report["phases"]["share_distance"].get<double>() << ", transitions: distance "
      << report["phases"]["transition_distance"].get<double>() << "\n";
  }
  t << "  kinematic Fréchet distance (" << d << " features)      " << report["frechet"]["distance"].get<double>() << "\n";
  const json& out = report["output"];
  t << "the output view: " << out["sequences"].get<size_t>() << " whole held-out sequences (" << std::setprecision(1)
    << out["seconds"].get<double>() << " s) through generate's path, generated vs real:\n";
  t << "                                   at 100 fps              at 20 fps\n";
  const auto row = [&](const char* name, const char* key, int precision) {
    t << "  " << std::left << std::setw(32) << name << std::right << std::setprecision(precision);
    for (const char* rate : {"at_100fps", "at_20fps"}) {
      const json& k = out[rate][key];
      t << std::setw(10) << k["generated"].get<double>() << " vs " << std::setw(8) << std::left << k["real"].get<double>()
        << std::right;
    }
    t << "\n";
  };
  row("wrist speed, mean (cm/s)", "wrist_speed_cm_s", 1);
  row("wrist acceleration (cm/s^2)", "wrist_acceleration_cm_s2", 0);
  row("wrist jerk (cm/s^3)", "wrist_jerk_cm_s3", 0);
  t << std::setprecision(3) << "  wrist speed Hellinger             " << out["at_100fps"]["wrist_speed_cm_s"]["hellinger"].get<double>()
    << "                   " << out["at_20fps"]["wrist_speed_cm_s"]["hellinger"].get<double>() << "\n"
    << "  wrist acceleration Hellinger      " << out["at_100fps"]["wrist_acceleration_cm_s2"]["hellinger"].get<double>()
    << "                   " << out["at_20fps"]["wrist_acceleration_cm_s2"]["hellinger"].get<double>() << "\n"
    << "  spread ratio, arms                " << out["at_100fps"]["spread_ratio_arms"].get<double>() << "\n"
    << "  100 fps / 20 fps wrist speed      " << out["speed_ratio_100_to_20"].get<double>() << "\n"
    << "  20 Hz line (1: none)              " << out["line_20hz"]["generated"].get<double>() << " vs "
    << out["line_20hz"]["real"].get<double>() << "\n"
    << "  GENEA average jerk, all joints    " << std::setprecision(0) << out["at_100fps"]["genea"]["jerk_cm_s3"]["generated"].get<double>()
    << " vs " << out["at_100fps"]["genea"]["jerk_cm_s3"]["real"].get<double>() << " cm/s^3, acceleration "
    << out["at_100fps"]["genea"]["acceleration_cm_s2"]["generated"].get<double>() << " vs "
    << out["at_100fps"]["genea"]["acceleration_cm_s2"]["real"].get<double>() << " cm/s^2, speed Hellinger "
    << std::setprecision(3) << out["at_100fps"]["genea"]["speed_hellinger"].get<double>() << "\n";
  const json& bt = out["beats"];
  t << "  beat consistency (sigma 0.1 s)    " << bt["beat_consistency"]["generated"].get<double>() << " vs "
    << bt["beat_consistency"]["real"].get<double>() << " (wrist-speed minima against " << std::setprecision(2)
    << bt["prosodic_peaks_per_s"].get<double>() << " prosodic peaks/s)\n" << std::setprecision(3);
  if (classified) {
    t << "  stroke onsets on peaks            " << bt["stroke_onsets_on_peaks"]["generated"].get<double>()
      << " generated, " << bt["stroke_onsets_on_peaks"]["real"].get<double>() << " real (classified), "
      << bt["stroke_onsets_on_peaks"]["annotated"].get<double>() << " annotated\n";
    const json& pa = out["phases_vs_annotation"];
    t << "  phases vs the annotation          weighted F1 " << pa["weighted_f1"]["generated"].get<double>()
      << " generated, " << pa["weighted_f1"]["real"].get<double>() << " real; share distance "
      << pa["share_distance"]["generated"].get<double>() << " / " << pa["share_distance"]["real"].get<double>() << "\n";
  }
  text = t.str();
  return report;
}

}  // namespace gesturecl::eval
