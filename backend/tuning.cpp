#include "backend/tuning.hpp"

#include <algorithm>
#include <stdexcept>

namespace gesturecl {

const std::vector<TuningParameter>& tuning_parameters() {
  static const std::vector<TuningParameter> parameters{
      {"gemm.family", {"cpu", "simt"}, "the GEMM's shape: register tiles (cpu) or work-group tiles (simt)"},
      {"gemm.register_tile", {"wide", "passes"}, "cpu shape: 8 x 32 outputs in one pass, or 6 x 32 in passes of 16"},
      {"gemm.simt_group", {"8", "16"}, "simt shape: work-items per work-group side"},
      {"gemm.simt_outputs", {"2", "4", "8"}, "simt shape: outputs per work-item along each side"},
      {"gemm.simt_local", {"0", "1"}, "simt shape: stage operands in local memory (1) or read them directly (0)"},
      {"gemm.simt_depth", {"8", "16", "32"}, "simt shape, staged: the k depth of a slice"},
      {"batchnorm.features_per_item", {"1", "16"}, "batch norm: features per work-item (16: one float16, the CPU shape)"},
      {"lstm.register_tile", {"wide", "passes"}, "the LSTM's fused steps: one pass of 8 x 32, or passes of 16 columns"},
      {"lstm.steps", {"fused", "simt", "gemm"}, "the LSTM's time steps: one fused kernel each in the CPU shape or the SIMT shape, or a GEMM and a pointwise kernel"},
      {"gru.register_tile", {"wide", "passes"}, "the GRU's fused steps: one pass of 8 x 32, or passes of 16 columns"},
      {"gru.steps", {"fused", "simt", "gemm"}, "the GRU's time steps: one fused kernel each in the CPU shape or the SIMT shape, or a GEMM and a pointwise kernel"},
  };
  return parameters;
}

std::vector<std::string> tuning_groups() { return {"gemm", "lstm", "gru", "batchnorm"}; }

void Tuning::set(const std::string& name, const std::string& value) {
  const auto& all = tuning_parameters();
  const auto p = std::find_if(all.begin(), all.end(), [&](const TuningParameter& t) { return name == t.name; });
  if (p == all.end()) {
    std::string names;
    for (const TuningParameter& t : all) names += (names.empty() ? "" : ", ") + std::string(t.name);
    throw std::invalid_argument("unknown tuning parameter '" + name + "' (known: " + names + ")");
  }
  if (std::find(p->values.begin(), p->values.end(), value) == p->values.end()) {
    std::string allowed;
    for (const std::string& v : p->values) allowed += (allowed.empty() ? "" : ", ") + v;
    throw std::invalid_argument("tuning parameter " + name + " = '" + value + "': expected one of " + allowed);
  }
  values_[name] = value;
}

std::optional<std::string> Tuning::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Tuning::describe() const {
  if (values_.empty()) return "defaults";
  std::string out;
  for (const auto& [name, value] : values_) out += (out.empty() ? "" : " ") + name + "=" + value;
  return out;
}

}  // namespace gesturecl
