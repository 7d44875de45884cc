// The kernels' tunable parameters: which shape (kernel family) and which tile sizes the layers
// build their programs with on one device. A Tuning holds values for some of them; a parameter
// it does not hold takes the device's default, chosen from its properties (Context). `gesturecl
// tune` (tune/tuner.hpp) measures the candidates and writes the fastest to a per-device file
// (tune/tuning_file.hpp), which every command then reads; a Context made without one uses the
// defaults everywhere (the tests do, so that their results never depend on a user's cache).
//
// Every parameter has a fixed set of values (tuning_parameters()); a value outside it is refused
// with the parameter's name, the value and the ones allowed.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace gesturecl {

struct TuningParameter {
  const char* name;                 // "gemm.simt_group"
  std::vector<std::string> values;  // the values allowed, as written in a tuning file
  const char* what;                 // one line for `gesturecl tune` and the docs
};

// Every tunable parameter, grouped by the operation (conformance family) whose kernels it shapes:
//   gemm.family          cpu | simt     kernels/gemm.cl's register tiles, or kernels/gemm_simt.cl's
//                                       work-group tiles (Context::kernel_family)
//   gemm.register_tile   wide | passes  the CPU shape's tile: 8 x 32 in one pass, or 6 x 32 in
//                                       passes of 16 columns (GEMM_TM)
//   gemm.simt_group      8 | 16         the SIMT shape's work-group side (GEMM_SIMT_WG)
//   gemm.simt_outputs    2 | 4 | 8      outputs per work-item along each side (GEMM_SIMT_WPT)
//   gemm.simt_local      0 | 1          operands staged in local memory, or read directly
//   gemm.simt_depth      8 | 16 | 32    the k depth of a staged slice (GEMM_SIMT_TK)
//   batchnorm.features_per_item  1 | 16  features per work-item of kernels/batchnorm.cl
//   lstm.register_tile   wide | passes  the LSTM's fused steps (kernels/rnn.cl, lstm.cl)
//   lstm.steps   fused | simt | gemm    a fused kernel per time step in the CPU shape or the SIMT
//                                       shape (lstm_forward_step_simt, ...), or the step's
//                                       product as a GEMM (the SIMT shape on a SIMT device) and a
//                                       pointwise kernel (nn::Lstm::steps, Context::recurrent_steps)
//   gru.register_tile    wide | passes  the GRU's fused steps (kernels/rnn.cl, gru.cl)
//   gru.steps    fused | simt | gemm    the same for the GRU (nn::Gru::steps)
const std::vector<TuningParameter>& tuning_parameters();

// The operation groups the parameters belong to, in order: "gemm", "lstm", "gru", "batchnorm".
std::vector<std::string> tuning_groups();

class Tuning {
 public:
  // Sets one parameter; throws std::invalid_argument naming it, the value and the values allowed
  // when either is unknown.
  void set(const std::string& name, const std::string& value);
  // The value held, or nothing (the device's default applies).
  std::optional<std::string> get(const std::string& name) const;
  const std::map<std::string, std::string>& values() const { return values_; }
  bool empty() const { return values_.empty(); }
  // Where these values came from, for `devices` and --verbose: a file's path, or "" (defaults).
  std::string source;
  // "gemm.family=simt gemm.simt_group=16 ...", or "defaults".
  std::string describe() const;

 private:
  std::map<std::string, std::string> values_;
};

}  // namespace gesturecl
