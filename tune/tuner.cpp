#include "tune/tuner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "backend/context.hpp"
#include "backend/profiling.hpp"
#include "conformance/compare.hpp"
#include "conformance/random.hpp"
#include "conformance/reference/batchnorm.hpp"
#include "conformance/reference/gemm.hpp"
#include "conformance/reference/gru.hpp"
#include "conformance/reference/lstm.hpp"
#include "conformance/rnn_util.hpp"
#include "nn/layers/batchnorm.hpp"
#include "nn/layers/gru.hpp"
#include "nn/layers/lstm.hpp"
#include "nn/ops/gemm.hpp"

namespace gesturecl::tune {

namespace {

using reference::RnnShape;

// One case of a group on one candidate's context: run() does the work once and returns the
// first mismatch against the reference ("" when every tensor is within its tolerance); work()
// is then timed.
struct CaseRun {
  std::function<std::string()> run;
  std::function<void()> work;
};
struct Case {
  std::string name;
  std::function<CaseRun(Context&)> make;
};

// The references, computed once per case on the first candidate and kept for the others, by
// "<group> <case>".
using References = std::map<std::string, std::vector<std::vector<double>>>;

std::string mismatch(const std::string& tensor, const std::vector<float>& got, const std::vector<double>& want,
                     Tolerance tol) {
  const Comparison c = compare(got, want, tol);
  if (c.ok()) return "";
  std::ostringstream out;
  out << tensor;
  if (c.size_mismatch) {
    out << ": " << c.got_size << " values, expected " << c.want_size;
  } else {
    out << "[" << c.first_bad << "]: got " << c.first_got << ", expected " << c.first_want << " (" << c.bad << " of "
        << c.count << " values outside the tolerance)";
  }
  return out.str();
}

std::vector<Case> gemm_cases(References& refs) {
  struct Shape {
    nn::GemmForm form;
    reference::Form ref;
    const char* form_name;
    int M, N, K;
  };
  std::vector<Shape> shapes;
  for (const auto& [M, N, K] : std::vector<std::tuple<int, int, int>>{{64, 1024, 256}, {6400, 63, 256}, {256, 1024, 512}}) {
    shapes.push_back({nn::GemmForm::NN, reference::Form::NN, "nn", M, N, K});
    shapes.push_back({nn::GemmForm::TN, reference::Form::TN, "tn", M, N, K});
    shapes.push_back({nn::GemmForm::NT, reference::Form::NT, "nt", M, N, K});
  }
  shapes.push_back({nn::GemmForm::NN, reference::Form::NN, "nn", 6400, 1024, 256});
  std::vector<Case> cases;
  std::uint32_t seed = 500;
  for (const Shape& s : shapes) {
    seed += 3;
    const std::string name = std::string(s.form_name) + " " + std::to_string(s.M) + "x" + std::to_string(s.N) + "x" +
                             std::to_string(s.K);
    cases.push_back({name, [s, seed, name = "gemm " + name, &refs](Context& ctx) {
      const int a_rows = s.ref == reference::Form::TN ? s.K : s.M, a_cols = s.ref == reference::Form::TN ? s.M : s.K;
      const int b_rows = s.ref == reference::Form::NT ? s.N : s.K, b_cols = s.ref == reference::Form::NT ? s.K : s.N;
      const auto A = random_values(size_t(a_rows) * a_cols, seed), B = random_values(size_t(b_rows) * b_cols, seed + 1);
      const auto bias = random_values(size_t(s.N), seed + 2);
      auto gemm = std::make_shared<nn::Gemm>(ctx);
      auto a = std::make_shared<Buffer<float>>(ctx, to_float(A));
      auto b = std::make_shared<Buffer<float>>(ctx, to_float(B));
      auto c = std::make_shared<Buffer<float>>(ctx, size_t(s.M) * s.N);
      auto bias_dev = std::make_shared<Buffer<float>>(ctx, to_float(bias));
      auto work = [=] {
        gemm->run(s.form, s.M, s.N, s.K, 0.75f, {a.get(), 0, a_cols}, {b.get(), 0, b_cols}, 0.0f, {c.get(), 0, s.N},
                  bias_dev.get());
      };
      auto run = [=, &refs]() -> std::string {
        work();
        auto& ref = refs[name];
        if (ref.empty()) {
          std::vector<double> C(size_t(s.M) * s.N, 0.0);
          reference::gemm(s.ref, s.M, s.N, s.K, 0.75, A, a_cols, B, b_cols, 0.0, C, s.N, &bias);
          ref.push_back(std::move(C));
        }
        const Tolerance tol{8e-6 * std::sqrt(double(s.K)), 1e-5 * std::sqrt(double(s.K))};
        return mismatch("C", c->download(), ref[0], tol);
      };
      return CaseRun{run, work};
    }});
  }
  return cases;
}

std::string rnn_name(const char* what, const RnnShape& s) {
  return std::string(what) + " T" + std::to_string(s.T) + " B" + std::to_string(s.B) + " H" + std::to_string(s.H);
}

std::vector<float> first(std::vector<float> v, size_t n) {
  v.resize(n);
  return v;
}

std::vector<Case> lstm_cases(References& refs) {
  const RnnShape s{100, 32, 256, 256};
  const std::string name = rnn_name("fwd+bwd", s);
  return {{name, [s, name = "lstm " + name, &refs](Context& ctx) {
    const size_t TBI = size_t(s.T) * s.B * s.I, TBH = size_t(s.T) * s.B * s.H, BH = size_t(s.B) * s.H;
    const reference::RnnParams p = random_rnn_params(s, 4, 611);
    const auto x = random_values(TBI, 612), h0 = random_values(BH, 613), c0 = random_values(BH, 614);
    const auto dout = random_values(TBH, 615);
    auto lstm = std::make_shared<nn::Lstm>(ctx, "lstm", s.I, s.H);
    upload_params(*lstm, p);
    auto x_dev = std::make_shared<Buffer<float>>(ctx, to_float(x));
    auto h0_dev = std::make_shared<Buffer<float>>(ctx, to_float(h0));
    auto c0_dev = std::make_shared<Buffer<float>>(ctx, to_float(c0));
    auto out = std::make_shared<Buffer<float>>(ctx, TBH);
    auto dout_dev = std::make_shared<Buffer<float>>(ctx, to_float(dout));
    auto dx = std::make_shared<Buffer<float>>(ctx, TBI);
    auto work = [=] {
      lstm->forward(*x_dev, s.T, s.B, {out.get(), s.H, 0}, h0_dev.get(), c0_dev.get(), false);
      lstm->backward({dout_dev.get(), s.H, 0}, nullptr, nullptr, dx.get(), false);
    };
    auto run = [=, &refs]() -> std::string {
      work();
      auto& ref = refs[name];
      if (ref.empty()) {
        const reference::RnnMasks none;
        const auto f = reference::lstm_forward(s, p, x, h0, c0, none, false);
        const std::vector<double> zeros(BH, 0.0);
        const auto g = reference::lstm_backward(s, p, x, h0, c0, none, false, f, dout, zeros, zeros);
        ref = {f.out, f.h_n, g.dx, g.dw_hh, g.dw_ih};
      }
      const Tolerance tol = grad_tolerance(s);
      for (const std::string& m :
           {mismatch("out", out->download(), ref[0], kFloatTolerance),
            mismatch("h_n", first(lstm->h_n().download(), BH), ref[1], kFloatTolerance),
            mismatch("dx", dx->download(), ref[2], tol), mismatch("weight_hh.grad", lstm->weight_hh.grad.download(), ref[3], tol),
            mismatch("weight_ih.grad", lstm->weight_ih.grad.download(), ref[4], tol)}) {
        if (!m.empty()) return m;
      }
      return "";
    };
    return CaseRun{run, work};
  }}};
}

std::vector<Case> gru_cases(References& refs) {
  std::vector<Case> cases;
  const RnnShape train_shape{100, 32, 256, 256}, generate_shape{400, 1, 256, 256};
  for (const RnnShape& s : {train_shape, generate_shape}) {
    const bool backward = s.B > 1;
    const std::string name = rnn_name(backward ? "fwd+bwd" : "fwd", s);
    cases.push_back({name, [s, backward, name = "gru " + name, &refs](Context& ctx) {
      const size_t TBI = size_t(s.T) * s.B * s.I, TBH = size_t(s.T) * s.B * s.H, BH = size_t(s.B) * s.H;
      const reference::RnnParams p = random_rnn_params(s, 3, 631);
      const auto x = random_values(TBI, 632), h0 = random_values(BH, 633), dout = random_values(TBH, 634);
      auto gru = std::make_shared<nn::Gru>(ctx, "gru", s.I, s.H);
      upload_params(*gru, p);
      auto x_dev = std::make_shared<Buffer<float>>(ctx, to_float(x));
      auto h0_dev = std::make_shared<Buffer<float>>(ctx, to_float(h0));
      auto out = std::make_shared<Buffer<float>>(ctx, TBH);
      auto dout_dev = std::make_shared<Buffer<float>>(ctx, to_float(dout));
      auto dx = std::make_shared<Buffer<float>>(ctx, TBI);
      auto work = [=] {
        gru->forward(*x_dev, s.T, s.B, {out.get(), s.H, 0}, h0_dev.get(), false);
        if (backward) gru->backward({dout_dev.get(), s.H, 0}, nullptr, dx.get(), false);
      };
      auto run = [=, &refs]() -> std::string {
        work();
        auto& ref = refs[name];
        if (ref.empty()) {
          const reference::RnnMasks none;
          const auto f = reference::gru_forward(s, p, x, h0, none, false);
          ref = {f.out};
          if (backward) {
            const auto g = reference::gru_backward(s, p, x, h0, none, false, f, dout, std::vector<double>(BH, 0.0));
            ref.insert(ref.end(), {g.dx, g.dw_hh, g.dw_ih});
          }
        }
        if (auto m = mismatch("out", out->download(), ref[0], kFloatTolerance); !m.empty()) return m;
        if (!backward) return "";
        const Tolerance tol = grad_tolerance(s);
        for (const std::string& m : {mismatch("dx", dx->download(), ref[1], tol),
                                     mismatch("weight_hh.grad", gru->weight_hh.grad.download(), ref[2], tol),
                                     mismatch("weight_ih.grad", gru->weight_ih.grad.download(), ref[3], tol)}) {
          if (!m.empty()) return m;
        }
        return "";
      };
      return CaseRun{run, work};
    }});
  }
  return cases;
}

std::vector<Case> batchnorm_cases(References& refs) {
  const int R = 6400, F = 256;
  const double eps = 1e-3, momentum = 0.99;
  const std::string name = "fwd+bwd training R" + std::to_string(R) + " F" + std::to_string(F);
  return {{name, [=, key = "batchnorm " + name, &refs](Context& ctx) {
    const auto x = random_values(size_t(R) * F, 651, -2.0, 3.0);
    const auto gamma = random_values(F, 652, 0.5, 1.5), beta = random_values(F, 653), dy = random_values(x.size(), 654);
    auto bn = std::make_shared<nn::BatchNorm>(ctx, "bn", F, static_cast<float>(momentum), static_cast<float>(eps));
    bn->weight.value.upload(to_float(gamma));
    bn->bias.value.upload(to_float(beta));
    auto x_dev = std::make_shared<Buffer<float>>(ctx, to_float(x));
    auto y = std::make_shared<Buffer<float>>(ctx, x.size());
    auto dy_dev = std::make_shared<Buffer<float>>(ctx, to_float(dy));
    auto dx = std::make_shared<Buffer<float>>(ctx, x.size());
    auto work = [=] {
      bn->forward(*x_dev, R, *y, true);
      bn->backward(*dy_dev, dx.get());
    };
    auto run = [=, &refs]() -> std::string {
      work();
      auto& ref = refs[key];
      if (ref.empty()) {
        const reference::BatchNormStats stats = reference::batch_stats(R, F, x);
        const auto g = reference::batchnorm_backward(R, F, x, gamma, stats, eps, dy, true);
        ref = {reference::batchnorm_forward(R, F, x, gamma, beta, stats, eps), g.dx, g.dgamma};
      }
      const Tolerance tol{3e-5 * std::sqrt(double(R)), 2e-4};
      for (const std::string& m : {mismatch("y", y->download(), ref[0], {1e-4, 1e-4}), mismatch("dx", dx->download(), ref[1], tol),
                                   mismatch("weight.grad", bn->weight.grad.download(), ref[2], tol)}) {
        if (!m.empty()) return m;
      }
      return "";
    };
    return CaseRun{run, work};
  }}};
}

Tuning with(const Tuning& base, const std::vector<std::pair<std::string, std::string>>& values) {
  Tuning t = base;
  for (const auto& [name, value] : values) t.set(name, value);
  return t;
}

std::string tile_label(const std::string& tile) { return tile == "wide" ? "wide tile (8 x 32)" : "tile passes (16 columns)"; }

struct Plan {
  std::vector<std::pair<Tuning, std::string>> candidates;  // values, label
  Tuning defaults;                                        // the defaults' values for the group
};

// The group's candidates on top of `base` (the earlier groups' winners), with the defaults.
Plan plan_group(const std::string& group, const DeviceInfo& device, const Tuning& base, bool quick) {
  Context plain(device);  // the device's defaults
  Plan plan;
  const auto tile = [](bool wide) { return std::string(wide ? "wide" : "passes"); };
  if (group == "gemm") {
    for (const char* t : {"wide", "passes"}) {
      plan.candidates.push_back({with(base, {{"gemm.family", "cpu"}, {"gemm.register_tile", t}}),
                                 std::string("cpu, ") + tile_label(t)});
    }
    const bool local_default = plain.gemm_simt().local;
    for (const int side : quick ? std::vector<int>{16} : std::vector<int>{8, 16}) {
      for (const int wpt : quick ? std::vector<int>{2, 4} : std::vector<int>{2, 4, 8}) {
        // 0: direct; quick: the device's default staging only.
        const std::vector<int> depths = quick ? std::vector<int>{local_default ? 16 : 0} : std::vector<int>{0, 8, 16, 32};
        for (const int depth : depths) {
          std::vector<std::pair<std::string, std::string>> v{{"gemm.family", "simt"},
                                                             {"gemm.simt_group", std::to_string(side)},
                                                             {"gemm.simt_outputs", std::to_string(wpt)},
                                                             {"gemm.simt_local", depth > 0 ? "1" : "0"}};
          if (depth > 0) v.push_back({"gemm.simt_depth", std::to_string(depth)});
          const std::string label = "simt " + std::to_string(side) + "x" + std::to_string(side) + ", " + std::to_string(wpt) +
                                    "x" + std::to_string(wpt) + " per item, " +
                                    (depth > 0 ? "local memory, depth " + std::to_string(depth) : std::string("direct"));
          plan.candidates.push_back({with(base, v), label});
        }
      }
    }
    if (plain.kernel_family() == Context::KernelFamily::Cpu) {
      plan.defaults = with(base, {{"gemm.family", "cpu"}, {"gemm.register_tile", tile(plain.wide_tile(Context::TileUser::Gemm))}});
    } else {
      const Context::GemmSimtShape& d = plain.gemm_simt();
      std::vector<std::pair<std::string, std::string>> v{{"gemm.family", "simt"},
                                                         {"gemm.simt_group", std::to_string(d.group)},
                                                         {"gemm.simt_outputs", std::to_string(d.outputs)},
                                                         {"gemm.simt_local", d.local ? "1" : "0"}};
      if (d.local) v.push_back({"gemm.simt_depth", std::to_string(d.depth)});
      plan.defaults = with(base, v);
    }
  } else if (group == "batchnorm") {
    plan.candidates.push_back({with(base, {{"batchnorm.features_per_item", "16"}}), "16 features per work-item"});
    plan.candidates.push_back({with(base, {{"batchnorm.features_per_item", "1"}}), "1 feature per work-item"});
    plan.defaults = with(base, {{"batchnorm.features_per_item", std::to_string(plain.batchnorm_features_per_item())}});
  } else {
    // Fused steps in the CPU shape with either register tile, in the SIMT shape (staged in local
    // memory or not as the GEMM: gemm.simt_local, tuned before), or each step as a GEMM (the
    // device's GEMM shape: the SIMT one on a SIMT device) and a pointwise kernel, where the tile
    // does not matter.
    const std::string tile_name = group + ".register_tile", steps = group + ".steps";
    for (const char* t : {"wide", "passes"}) {
      plan.candidates.push_back({with(base, {{steps, "fused"}, {tile_name, t}}), "fused steps, " + tile_label(t)});
    }
    plan.candidates.push_back({with(base, {{steps, "simt"}}), "fused steps, SIMT shape"});
    plan.candidates.push_back({with(base, {{steps, "gemm"}}), "steps as GEMM + pointwise"});
    const Context::TileUser user = group == "lstm" ? Context::TileUser::Lstm : Context::TileUser::Gru;
    const Context::RecurrentSteps own = plain.recurrent_steps(user);
    if (own == Context::RecurrentSteps::Fused) {
      plan.defaults = with(base, {{steps, "fused"}, {tile_name, tile(plain.wide_tile(user))}});
    } else {
      plan.defaults = with(base, {{steps, Context::steps_name(own)}});
    }
  }
  return plan;
}

constexpr double kMargin = 1.03;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

double Candidate::total() const {
  double t = 0.0;
  for (const double s : seconds) t += s;
  return t;
}

Tuning TuneReport::best() const {
  Tuning t;
  for (const GroupResult& g : groups) {
    if (g.best < 0) continue;
    for (const auto& [name, value] : g.candidates[size_t(g.best)].values.values()) {
      if (name.rfind(g.group + ".", 0) == 0) t.set(name, value);
    }
  }
  return t;
}

TuneReport run_tuner(const DeviceInfo& device, const TuneOptions& options) {
  for (const char* env : {"GESTURECL_KERNEL_FAMILY", "GESTURECL_REGISTER_TILE"}) {
    const char* v = std::getenv(env);
    if (v != nullptr && *v != '\0') {
      throw std::runtime_error(std::string(env) + " is set (" + v + "): it overrides every candidate, so the tuner "
                               "would measure one shape many times; unset it to tune");
    }
  }
  const std::vector<std::string> all = tuning_groups();
  for (const std::string& g : options.groups) {
    if (std::find(all.begin(), all.end(), g) == all.end()) {
      throw std::invalid_argument("tune: no group '" + g + "' (the groups: gemm, lstm, gru, batchnorm)");
    }
  }
  TuneReport report;
  report.device = device.label();
  report.quick = options.quick;
  report.runs = options.quick ? 3 : 5;
  const double budget = options.quick ? 1.0 : 3.0;  // seconds of timed runs per case
  {
    const std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    report.date = date;
  }
  {
    Context probe(device);
    report.timed = probe.timestamps_usable();
  }
  References refs;
  Tuning base;  // the winners so far
  for (const std::string& group : all) {
    if (!options.groups.empty() && std::find(options.groups.begin(), options.groups.end(), group) == options.groups.end()) {
      continue;
    }
    const std::vector<Case> cases = group == "gemm"        ? gemm_cases(refs)
                                    : group == "lstm"      ? lstm_cases(refs)
                                    : group == "gru"       ? gru_cases(refs)
                                                           : batchnorm_cases(refs);
    Plan plan = plan_group(group, device, base, options.quick);
    GroupResult result;
    result.group = group;
    for (const Case& c : cases) result.cases.push_back(c.name);
    const auto same = [&](const Tuning& a, const Tuning& b) { return a.values() == b.values(); };
    bool default_listed = false;
    for (const auto& [values, label] : plan.candidates) default_listed = default_listed || same(values, plan.defaults);
    if (!default_listed) plan.candidates.insert(plan.candidates.begin(), {plan.defaults, "the defaults"});
    int index = 0;
    for (const auto& [values, label] : plan.candidates) {
      ++index;
      Candidate cand;
      cand.values = values;
      cand.values.source = "a tune candidate";
      cand.label = label;
      cand.is_default = same(values, plan.defaults);
      try {
        Context ctx(device, cand.values);
        std::vector<double> seconds;
        for (const Case& c : cases) {
          CaseRun r = c.make(ctx);
          const std::string bad = r.run();
          if (!bad.empty()) throw std::runtime_error(c.name + " " + bad);
          // Up to report.runs timed runs, fewer where they pass the time budget (at least one):
          // a case that takes seconds on a slow driver is measured less often, not for minutes.
          std::vector<double> runs;
          double spent = 0.0;
          while (int(runs.size()) < report.runs && (runs.empty() || spent < budget)) {
            runs.push_back(measure_seconds(ctx, r.work));
            spent += runs.back();
          }
          seconds.push_back(median(runs));
        }
        cand.pass = true;
        cand.seconds = seconds;
      } catch (const std::exception& e) {
        cand.pass = false;
        cand.failure = e.what();
      }
      if (options.progress) {
        char line[64];
        std::snprintf(line, sizeof line, "%.2f ms", cand.total() * 1e3);
        *options.progress << "tune: " << group << " " << index << "/" << plan.candidates.size() << " " << label
                          << (cand.is_default ? " (default)" : "") << ": "
                          << (cand.pass ? std::string(line) : "FAILED: " + cand.failure) << "\n";
      }
      result.candidates.push_back(std::move(cand));
    }
    for (size_t i = 0; i < result.candidates.size(); ++i) {
      const Candidate& c = result.candidates[i];
      if (c.is_default) result.default_index = int(i);
      if (c.pass && (result.best < 0 || c.total() < result.candidates[size_t(result.best)].total())) result.best = int(i);
    }
    // A candidate other than the defaults must beat them by kMargin in a confirmation round:
    // both timed again, run for run in turn, so that a change in the machine's load between
    // their first measurements cannot pick the winner; closer than the margin is the noise of a
    // shared machine, and the defaults stay.
    if (result.best >= 0 && result.default_index >= 0 && result.best != result.default_index &&
        result.candidates[size_t(result.default_index)].pass) {
      const Candidate& f = result.candidates[size_t(result.best)];
      const Candidate& d = result.candidates[size_t(result.default_index)];
      Context cf(device, f.values), cd(device, d.values);
      double tf = 0.0, td = 0.0;
      for (const Case& c : cases) {
        CaseRun rf = c.make(cf), rd = c.make(cd);
        rf.work();  // program builds, workspaces
        rd.work();
        std::vector<double> runs_f, runs_d;
        double spent = 0.0;
        while (int(runs_f.size()) < report.runs && (runs_f.empty() || spent < budget)) {
          runs_d.push_back(measure_seconds(cd, rd.work));
          runs_f.push_back(measure_seconds(cf, rf.work));
          spent += runs_f.back() + runs_d.back();
        }
        tf += median(runs_f);
        td += median(runs_d);
      }
      result.confirm_best_seconds = tf;
      result.confirm_default_seconds = td;
      if (tf * kMargin > td) {
        result.best = result.default_index;
        result.within_margin = true;
      }
      if (options.progress) {
        char line[160];
        std::snprintf(line, sizeof line, "tune: %s confirmation, in turn: %s %.2f ms, the defaults %.2f ms: %s\n",
                      group.c_str(), f.label.c_str(), tf * 1e3, td * 1e3,
                      result.within_margin ? "the defaults stay" : "confirmed");
        *options.progress << line;
      }
    }
    if (result.best >= 0) base = result.candidates[size_t(result.best)].values;
    base.source.clear();
    report.groups.push_back(std::move(result));
  }
  return report;
}

std::string format_report(const TuneReport& report) {
  std::ostringstream out;
  out << "tune on " << report.device << " (" << (report.quick ? "quick" : "full") << ", median of up to " << report.runs
      << " runs per case, " << (report.timed ? "device time" : "wall time") << ")\n";
  char buf[64];
  for (const GroupResult& g : report.groups) {
    out << "\n" << g.group << ": ms per case\n";
    out << "  " << std::string(56, ' ');
    for (size_t c = 0; c < g.cases.size(); ++c) {
      std::snprintf(buf, sizeof buf, " %9s", ("#" + std::to_string(c + 1)).c_str());
      out << buf;
    }
    out << "     total\n";
    for (size_t i = 0; i < g.candidates.size(); ++i) {
      const Candidate& c = g.candidates[i];
      std::string label = c.label + (c.is_default ? " (default)" : "");
      label = (int(i) == g.best ? "* " : "  ") + label;
      label.resize(58, ' ');
      out << label;
      if (!c.pass) {
        out << " FAILED: " << c.failure << "\n";
        continue;
      }
      for (const double s : c.seconds) {
        std::snprintf(buf, sizeof buf, " %9.2f", s * 1e3);
        out << buf;
      }
      std::snprintf(buf, sizeof buf, " %9.2f\n", c.total() * 1e3);
      out << buf;
    }
    for (size_t c = 0; c < g.cases.size(); ++c) out << "  #" << c + 1 << " " << g.cases[c] << "\n";
    if (g.best < 0) {
      out << "  no candidate passed: " << g.group << " keeps its defaults\n";
      continue;
    }
    const Candidate& best = g.candidates[size_t(g.best)];
    out << "  chosen: " << best.label;
    if (g.confirm_best_seconds > 0) {
      std::snprintf(buf, sizeof buf, "%.2f ms against the defaults' %.2f", g.confirm_best_seconds * 1e3,
                    g.confirm_default_seconds * 1e3);
      out << (g.within_margin ? " (the fastest, confirmed in turn with the defaults, took " : " (confirmed in turn: ")
          << buf << (g.within_margin ? ": not 3 % faster, so the defaults stay)" : ")");
    }
    if (g.default_index >= 0 && g.candidates[size_t(g.default_index)].pass) {
      const Candidate& d = g.candidates[size_t(g.default_index)];
      std::snprintf(buf, sizeof buf, "%.3f", d.total() / best.total());
      out << "; speed against the defaults " << buf << "x; per case:";
      for (size_t c = 0; c < g.cases.size(); ++c) {
        std::snprintf(buf, sizeof buf, " %.2f", d.seconds[c] / best.seconds[c]);
        out << buf;
      }
    }
    out << "\n";
  }
  return out.str();
}

std::string report_json(const TuneReport& report, const std::string& previous) {
  nlohmann::json doc;
  doc["device"] = report.device;
  doc["mode"] = report.quick ? "quick" : "full";
  doc["timing"] = report.timed ? "device" : "wall";
  doc["runs_per_case"] = report.runs;
  doc["date"] = report.date;
  doc["groups"] = nlohmann::json::array();
  for (const GroupResult& g : report.groups) {
    nlohmann::json group;
    group["group"] = g.group;
    group["cases"] = g.cases;
    if (g.confirm_best_seconds > 0) {
      group["confirmation"] = {{"fastest_seconds", g.confirm_best_seconds}, {"defaults_seconds", g.confirm_default_seconds},
                               {"defaults_stay", g.within_margin}};
    }
    group["candidates"] = nlohmann::json::array();
    for (size_t i = 0; i < g.candidates.size(); ++i) {
      const Candidate& c = g.candidates[i];
      nlohmann::json e;
      e["label"] = c.label;
      nlohmann::json values = nlohmann::json::object();
      for (const auto& [name, value] : c.values.values()) {
        if (name.rfind(g.group + ".", 0) == 0) values[name] = value;
      }
      e["parameters"] = values;
      e["default"] = c.is_default;
      e["chosen"] = int(i) == g.best;
      if (int(i) == g.best && g.within_margin) e["chosen_within_margin"] = true;
      e["pass"] = c.pass;
      if (c.pass) e["seconds"] = c.seconds;
      else e["failure"] = c.failure;
      group["candidates"].push_back(e);
    }
    doc["groups"].push_back(group);
  }
  // The groups measured before and not now keep their record.
  const nlohmann::json before = nlohmann::json::parse(previous.empty() ? "{}" : previous, nullptr, false);
  if (before.is_object() && before.contains("groups") && before["groups"].is_array()) {
    for (const nlohmann::json& g : before["groups"]) {
      if (!g.is_object() || !g.contains("group")) continue;
      bool measured = false;
      for (const GroupResult& now : report.groups) measured = measured || g["group"] == now.group;
      if (!measured) doc["groups"].push_back(g);
    }
  }
  return doc.dump();
}

}  // namespace gesturecl::tune
