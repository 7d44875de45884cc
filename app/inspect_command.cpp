// `gesturecl inspect CHECKPOINT`: the metadata of a checkpoint, and per network its layers
// (kind and sizes, read from the tensors' names and shapes) with their parameter counts, each
// tensor whose stored shape is not its layer's marked (then exit status 1). Needs no OpenCL
// device.
#include <cstdio>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <iostream>
#include <map>
#include <set>

#include "app/command.hpp"
#include "config/model_skeleton.hpp"
#include "io/text.hpp"
#include "nn/checkpoint.hpp"

namespace gesturecl::app {

namespace {

std::string with_commas(std::size_t n) {
  std::string s = std::to_string(n);
  for (int i = int(s.size()) - 3; i > 0; i -= 3) s.insert(size_t(i), ",");
  return s;
}

std::size_t count(const io::Tensor& t) {
  std::size_t n = 1;
  for (long d : t.shape) n *= size_t(d);
  return n;
}

std::string shape_text(const io::Tensor& t) {
  std::string s = "[";
  for (size_t i = 0; i < t.shape.size(); ++i) s += (i ? ", " : "") + std::to_string(t.shape[i]);
  return s + "]";
}

// A layer's kind from its tensors ("weight", "weight_ih_l0", "running_mean", ...). Shapes come
// from a file and may be anything: a tensor of the wrong rank, or a zero dimension where the
// kind divides by it, gives "?" with the shape instead of a description.
std::string describe(const std::map<std::string, const io::Tensor*>& t) {
  auto has = [&](const char* n) { return t.count(n) != 0; };
  auto rank = [&](const char* n, size_t r) { return has(n) && t.at(n)->shape.size() == r; };
  auto unknown = [&](const char* n) { return "? (" + std::string(n) + " has shape " + shape_text(*t.at(n)) + ")"; };
  for (const auto& [part, tensor] : t) {
    for (long d : tensor->shape)
      if (d == 0) return "? (" + part + " has shape " + shape_text(*tensor) + ")";
  }
  if (has("weight_ih_l0") && has("weight_hh_l0")) {
    if (!rank("weight_ih_l0", 2)) return unknown("weight_ih_l0");
    if (!rank("weight_hh_l0", 2) || t.at("weight_hh_l0")->shape[1] <= 0) return unknown("weight_hh_l0");
    const long H = t.at("weight_hh_l0")->shape[1], G = t.at("weight_ih_l0")->shape[0] / H;
    const long I = t.at("weight_ih_l0")->shape[1];
    const std::string kind = G == 3 ? "GRU" : G == 4 ? "LSTM" : "RNN";
    if (has("weight_ih_l0_reverse")) return "Bi" + kind + " " + std::to_string(I) + " -> 2 x " + std::to_string(H);
    return kind + " " + std::to_string(I) + " -> " + std::to_string(H);
  }
  if (has("running_mean")) {
    if (!rank("running_mean", 1)) return unknown("running_mean");
    return "BatchNorm " + std::to_string(t.at("running_mean")->shape[0]);
  }
  if (rank("weight", 3)) {
    const auto& s = t.at("weight")->shape;
    return "MinibatchDiscrimination " + std::to_string(s[0]) + " -> " + std::to_string(s[0] + s[1]) + " (" +
           std::to_string(s[1]) + " kernels x " + std::to_string(s[2]) + " dims)";
  }
  if (rank("weight", 2)) {
    const auto& s = t.at("weight")->shape;
    return "Dense " + std::to_string(s[1]) + " -> " + std::to_string(s[0]);
  }
  if (has("weight")) return unknown("weight");
  return "?";
}

// The shapes a layer's tensors must have, given the sizes its 1-D tensors fix (a bias's
// length; a batch norm's features), against their stored shapes: each tensor stored with
// another shape (a 2-D weight stored 1-D, a transposed one) as "weight_ih_l0 is stored as
// [3072]; the GRU layer's is [48, 64]". Such a checkpoint does not load (nn/checkpoint.hpp
// refuses it); inspect says so instead of describing it as if it were whole.
std::vector<std::string> shape_problems(const std::map<std::string, const io::Tensor*>& t) {
  std::vector<std::string> out;
  auto expect = [&](const std::string& part, const std::vector<long>& want, const std::string& kind) {
    const auto it = t.find(part);
    if (it == t.end() || it->second->shape == want) return;
    io::Tensor w;
    w.shape = want;
    out.push_back(part + " is stored as " + shape_text(*it->second) + "; the " + kind + " layer's is " + shape_text(w));
  };
  auto size = [&](const char* part) { return t.count(part) ? long(count(*t.at(part))) : 0L; };
  if (t.count("weight_hh_l0") && t.count("bias_ih_l0")) {  // recurrent: GH = the bias's length
    const long GH = size("bias_ih_l0");
    if (GH <= 0) return out;
    for (const char* suffix : {"", "_reverse"}) {
      const std::string s(suffix);
      if (!t.count("weight_ih_l0" + s)) continue;
      expect("weight_ih_l0" + s, {GH, long(count(*t.at("weight_ih_l0" + s))) / GH}, "recurrent");
      expect("weight_hh_l0" + s, {GH, long(count(*t.at("weight_hh_l0" + s))) / GH}, "recurrent");
      expect("bias_ih_l0" + s, {GH}, "recurrent");
      expect("bias_hh_l0" + s, {GH}, "recurrent");
    }
  } else if (t.count("running_mean")) {  // batch norm: four vectors of F
    const long F = size("running_mean");
    for (const char* part : {"weight", "bias", "running_mean", "running_var"}) expect(part, {F}, "batch-norm");
  } else if (t.count("weight") && t.count("bias") && t.at("weight")->shape.size() != 3) {  // dense: (O, I), (O)
    const long O = size("bias");
    if (O <= 0) return out;
    expect("weight", {O, size("weight") / O}, "Dense");
    expect("bias", {O}, "Dense");
  }
  return out;
}

// "27 speech and 63 motion features (F0 mean 180.2 Hz, deviation 61.0)", or "(none)".
std::string describe_normalisation(const std::string& text) {
  if (text.empty() || text == "{}") return "(none)";
  try {
    const nlohmann::json z = nlohmann::json::parse(text);
    const auto& sm = z.at("speech_mean");
    const auto& ss = z.at("speech_std");
    std::ostringstream out;
    out << sm.size() << " speech and " << z.at("motion_mean").size() << " motion features' means and deviations";
    if (!sm.empty() && ss.size() == sm.size() && sm.back().is_number() && ss.back().is_number()) {
      out << std::fixed << std::setprecision(1) << " (F0: mean " << sm.back().get<double>() << " Hz, deviation "
          << ss.back().get<double>() << ")";
    }
    return out.str();
  } catch (const std::exception& e) {
    return std::string("(unreadable: ") + e.what() + ")";
  }
}

// The provenance lines (train/provenance.hpp), or why there are none.
std::string describe_provenance(const std::string& text) {
  try {
    const nlohmann::json p = nlohmann::json::parse(text);
    if (!p.is_object() || p.empty()) return "  provenance: none recorded (a checkpoint from before it was recorded, or from init)\n";
    std::ostringstream out;
    const auto str = [&](const char* key) { return p.contains(key) && p[key].is_string() ? p[key].get<std::string>() : std::string("?"); };
    out << "  built from gesturecl " << str("gesturecl_version") << ", commit " << str("gesturecl_commit") << "\n"
        << "  trained on " << str("device") << " (" << str("device_type") << "; " << str("platform") << ", driver "
        << str("driver_version") << ")";
    if (p.contains("ranks") && p["ranks"].is_number() && p["ranks"].get<int>() > 1) out << " x " << p["ranks"].get<int>() << " ranks";
    out << "\n";
    if (p.contains("dataset") && p["dataset"].is_object()) {
      const nlohmann::json& d = p["dataset"];
      const int takes = d.value("takes", 0);
      out << "  dataset " << d.value("path", std::string("?")) << ": " << takes << (takes == 1 ? " take, " : " takes, ")
          << d.value("seconds", 0.0) << " s, dataset.json FNV-1a " << d.value("index_fnv1a64", std::string("?")) << "\n";
    }
    if (p.contains("skeleton") && p["skeleton"].is_object() && p["skeleton"].contains("bone_lengths_cm") &&
        p["skeleton"]["bone_lengths_cm"].is_array() && p["skeleton"]["bone_lengths_cm"].size() == size_t(config::kModelJoints)) {
      out << "  training skeleton, bone lengths (cm, from each joint's parent):";
      out << std::fixed << std::setprecision(1);
      for (int j = 0; j < config::kModelJoints; ++j) {
        const nlohmann::json& v = p["skeleton"]["bone_lengths_cm"][size_t(j)];
        out << " " << config::model_joint_names()[size_t(j)] << " " << (v.is_number() ? v.get<double>() : 0.0);
      }
      out << std::defaultfloat << "\n";
    }
    if (p.contains("stage_steps") && p["stage_steps"].is_object()) {
      out << "  steps per stage:";
      for (const auto& [stage, steps] : p["stage_steps"].items()) out << " " << stage << " " << steps.dump();
      out << "\n";
    }
    return out.str();
  } catch (const std::exception& e) {
    return std::string("  provenance: unreadable (") + e.what() + ")\n";
  }
}

}  // namespace

namespace {
int run_inspect(const std::string& path, bool print_config) {
  const io::TensorFile file = io::read_safetensors(path);
  const nn::CheckpointInfo info = nn::checkpoint_info(file, path);
  std::cout << "checkpoint " << path << "\n"
            << "  format gesturecl-checkpoint, version " << info.format_version << "\n"
            << "  stage " << (info.stage.empty() ? "(none)" : info.stage) << ", step " << info.step << "\n"
            << "  normalisation " << describe_normalisation(info.normalisation) << "\n"
            << describe_provenance(info.provenance);
  if (print_config) {
    std::cout << "  config:\n";
    std::string line;
    for (char c : info.config + "\n") {
      if (c == '\n') { std::cout << "    " << line << "\n"; line.clear(); }
      else line += c;
    }
  } else {
    std::size_t lines = 0;
    for (char c : info.config) lines += c == '\n';
    std::cout << "  config " << lines << " lines (--config prints it)\n";
  }

  // Layers: "<network>.<layer>" -> its tensors by their last name part.
  std::map<std::string, std::map<std::string, const io::Tensor*>> layers;
  for (const auto& [name, t] : file.tensors) {
    const auto dot = name.rfind('.');
    layers[name.substr(0, dot)][name.substr(dot + 1)] = &t;
  }
  std::vector<std::string> order = info.layer_order;
  std::set<std::string> listed(order.begin(), order.end());
  for (const auto& [layer, t] : layers)
    if (!listed.count(layer)) order.push_back(layer);

  std::size_t total = 0, misshapen = 0;
  for (const std::string& net : info.networks) {
    std::size_t net_params = 0;
    std::vector<std::string> rows;
    for (const std::string& layer : order) {
      if (layer.compare(0, net.size() + 1, net + ".") != 0 || !layers.count(layer)) continue;
      std::size_t params = 0, state = 0;
      for (const auto& [part, t] : layers.at(layer)) {
        (part == "running_mean" || part == "running_var" ? state : params) += count(*t);
      }
      net_params += params;
      char row[256];
      std::snprintf(row, sizeof row, "    %-12s %-52s %12s%s", layer.substr(net.size() + 1).c_str(),
                    describe(layers.at(layer)).c_str(), with_commas(params).c_str(),
                    state ? ("  (+" + with_commas(state) + " running statistics)").c_str() : "");
      rows.push_back(row);
      for (const std::string& problem : shape_problems(layers.at(layer))) {
        rows.push_back("      ! " + problem);
        ++misshapen;
      }
    }
    std::cout << "\n  " << net << "  " << with_commas(net_params) << " parameters\n";
    for (const std::string& r : rows) std::cout << r << "\n";
    total += net_params;
  }
  std::cout << "\n  total " << with_commas(total) << " parameters in " << info.networks.size()
            << " networks\n";
  if (misshapen > 0) {
    std::cerr << "gesturecl: error: " << path << ": " << io::count(long(misshapen), "tensor")
              << " stored with a shape other than its layer's (marked !): the checkpoint does not load\n";
    return 1;
  }
  return 0;
}
}  // namespace

Command add_inspect_command(CLI::App& cli, const GlobalOptions&) {
  CLI::App* sub = cli.add_subcommand("inspect", "Print a checkpoint's metadata, where it comes from and, per network, its "
                                                "layers and parameter counts (needs no OpenCL device)");
  auto path = std::make_shared<std::string>();
  auto print_config = std::make_shared<bool>(false);
  sub->add_option("checkpoint", *path, "checkpoint (.safetensors)")->required()->check(CLI::ExistingFile);
  sub->add_flag("--config", *print_config, "print the stored config in full");
  return {sub, [path, print_config] { return run_inspect(*path, *print_config); }, true};
}

}  // namespace gesturecl::app
