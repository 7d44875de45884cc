#include "train/evaluate.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "data/model_skeleton.hpp"
#include "nn/formats/checkpoint.hpp"
#include "train/batches.hpp"
#include "train/dataset_cache.hpp"
#include "train/metrics.hpp"
#include "train/motion_metrics.hpp"
#include "train/steps.hpp"

namespace gesturecl::train {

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

json structure_json(const PhaseStructure& p) {
  return {{"share", p.share}, {"mean_seconds", p.mean_seconds}, {"transitions", p.transitions}};
}

}  // namespace

json evaluate_run(Context& ctx, const std::string& run_dir, const EvalOptions& o, std::string& text) {
  const std::string model = (fs::path(run_dir) / "model.safetensors").string();
  if (!fs::exists(model)) throw std::runtime_error(model + ": missing (has the run finished?)");
  const nn::CheckpointInfo info = nn::read_checkpoint_info(model);
  const Config config = parse_config(info.config, model + " (its config)");
  std::string cache_dir = o.cache;
  if (cache_dir.empty()) {
    std::ifstream in(fs::path(run_dir) / "dataset.txt");
    std::getline(in, cache_dir);
    if (cache_dir.empty()) throw std::runtime_error(run_dir + ": does not say which dataset it was trained on; pass --data CACHE");
  }
  DatasetCache cache = read_cache(cache_dir);
  // The model's normalisation is the one it was trained with.
  cache.normalisation = parse_normalisation(info.normalisation, model);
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
  nn::load_checkpoint(model, {&nets.generator, &nets.phase_classifier});
  Steps steps(ctx, nets, config, cache.normalisation);
  const int C = nets.phase_classifier.classes();
  Confusion conf(C);
  Windows real, gen;
  real.T = gen.T = T;
  real.values = gen.values = 63;
  std::vector<int> real_labels, gen_labels;
  std::vector<bool> consecutive;
  data::WindowOptions wo;
  wo.frames = T;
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
    const std::vector<float> pr = steps.classify(b.motion, b).download();
    for (size_t r = 0; r < host.labels.size(); ++r) {
      const float* row = &pr[r * size_t(C)];
      conf.add(int(std::max_element(row, row + C) - row), host.labels[r]);
    }
    append_labels(real_labels, pr, T, Bn, C);
    append_labels(gen_labels, steps.classify(steps.generated(), b).download(), T, Bn, C);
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
  json cls = {{"classes", C}, {"weighted_f1", conf.weighted_f1()}, {"accuracy", conf.accuracy()}, {"frames", conf.total()}};
  for (int c = 0; c < C; ++c) cls["per_class"].push_back({{"f1", conf.f1(c)}, {"support", conf.support(c)}});
  report["classifier"] = cls;
  report["discriminators"] = discriminators(run_dir);
  // Motion.
  const std::vector<double> sr = joint_spread(real), sg = joint_spread(gen);
  std::vector<double> ratio(sr.size());
  double arm_ratio = 0;
  for (size_t j = 0; j < sr.size(); ++j) ratio[j] = sr[j] > 0 ? sg[j] / sr[j] : 0.0;
  for (int j : data::arm_joints()) arm_ratio += ratio[size_t(j)] / data::kArmJoints;
  const int lw = data::model_joint("left_wrist"), rw = data::model_joint("right_wrist");
  const auto both = [&](const Windows& w, std::vector<double> (*f)(const Windows&, int)) {
    std::vector<double> v = f(w, lw), r = f(w, rw);
    v.insert(v.end(), r.begin(), r.end());
    return v;
  };
  const auto percentile = [](std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + long(q * (v.size() - 1)), v.end());
    return v[size_t(q * (v.size() - 1))];
  };
  const auto histograms = [&](const std::vector<double>& r, const std::vector<double>& g) {
    const double top = 1.5 * percentile(r, 0.99);
    const std::vector<double> hr = histogram(r, 40, top), hg = histogram(g, 40, top);
    return json{{"top", top}, {"bins", 40}, {"real", hr}, {"generated", hg}, {"hellinger", hellinger(hr, hg)}};
  };
  const std::vector<double> vr = both(real, joint_speeds), vg = both(gen, joint_speeds);
  const std::vector<double> ar = both(real, joint_accelerations), ag = both(gen, joint_accelerations);
  const std::vector<double> jr = both(real, joint_jerks), jg = both(gen, joint_jerks);
  const auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / double(v.size());
  };
  report["motion"] = {{"spread_real_cm", sr},
                      {"spread_generated_cm", sg},
                      {"spread_ratio", ratio},
                      {"spread_ratio_arms", arm_ratio},
                      {"wrist_speed_cm_s", histograms(vr, vg)},
                      {"wrist_acceleration_cm_s2", histograms(ar, ag)},
                      {"wrist_speed_mean_cm_s", {{"real", mean(vr)}, {"generated", mean(vg)}}},
                      {"wrist_jerk_mean_cm_s3", {{"real", mean(jr)}, {"generated", mean(jg)}}},
                      {"window_jump_cm2", {{"real", continuity_jump(real, consecutive)},
                                           {"generated", continuity_jump(gen, consecutive)}}},
                      {"finger_error_cm2", finger_error(gen, real, config.skeleton.finger_pairs)}};
  const PhaseStructure pr = phase_structure(real_labels, real.count, T, C, 20.0),
                       pg = phase_structure(gen_labels, gen.count, T, C, 20.0);
  report["phases"] = {{"real", structure_json(pr)},
                      {"generated", structure_json(pg)},
                      {"share_distance", share_distance(pr, pg)},
                      {"transition_distance", transition_distance(pr, pg)}};
  std::vector<double> fr, fg;
  int d = 0;
  kinematic_features(real, gen, data::arm_joints(), fr, fg, d);
  report["frechet"] = {{"features", "positions and velocities of the 16 arm joints, standardised by the real motion"},
                       {"dims", d},
                       {"distance", frechet_distance(fr, fg, d)}};

  // The tables.
  std::ostringstream t;
  t << std::fixed << std::setprecision(3);
  t << "eval: " << run_dir << " on " << report["split"].get<std::string>() << " windows of " << cache_dir << ": "
    << real.count << " windows of " << T << " frames at 20 fps from the 5 offsets (" << std::setprecision(1)
    << report["window_seconds"].get<double>() << " s of windows)\n" << std::setprecision(3);
  t << "classifier on real motion (Table 2's layout):\n" << f1_table(conf);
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
    << "  wrist speed, mean (cm/s)                          " << mean(vg) << " vs " << mean(vr)
    << ", Hellinger " << m["wrist_speed_cm_s"]["hellinger"].get<double>() << "\n"
    << "  wrist acceleration Hellinger                      " << m["wrist_acceleration_cm_s2"]["hellinger"].get<double>()
    << "\n"
    << "  wrist jerk, mean (cm/s^3)                         " << std::setprecision(0) << mean(jg) << " vs " << mean(jr)
    << std::setprecision(3) << "\n"
    << "  jump between consecutive windows, eq. 4 (cm^2)    " << m["window_jump_cm2"]["generated"].get<double>()
    << " vs " << m["window_jump_cm2"]["real"].get<double>() << "\n"
    << "  finger error, eq. 5 (cm^2)                        " << m["finger_error_cm2"].get<double>() << "\n"
    << "  phase shares: distance " << report["phases"]["share_distance"].get<double>() << ", transitions: distance "
    << report["phases"]["transition_distance"].get<double>() << "\n"
    << "  kinematic Fréchet distance (" << d << " features)      " << report["frechet"]["distance"].get<double>() << "\n";
  text = t.str();
  return report;
}

}  // namespace gesturecl::train
