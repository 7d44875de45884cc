// Shared pieces of the LSTM, BiLSTM and GRU tests: the shape sweep, random parameters, and
// moving parameters and gradients between a device layer and the reference.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "backend/device.hpp"
#include "conformance/rnn_util.hpp"
#include "nn/optim/optim.hpp"
#include "nn/layers/recurrent.hpp"
#include "conformance/reference/rnn_common.hpp"
#include "tests/test_data.hpp"
#include "tests/tolerance.hpp"

namespace gesturecl::testing {

struct RnnCase {
  std::string name;
  reference::RnnShape shape;
  float p_input = 0.0f, p_recurrent = 0.0f;  // dropout (training mode when either is > 0)
};

// Sizes 1, 3, 7, 33, 93, 257 for batch, features and hidden units, T from 1 to 100, with and
// without dropout.
inline std::vector<RnnCase> rnn_sweep() {
  return {
      {"T1_B1_I1_H1", {1, 1, 1, 1}},
      {"T3_B3_I7_H3", {3, 3, 7, 3}},
      {"T7_B7_I3_H7", {7, 7, 3, 7}},
      {"T2_B33_I93_H33", {2, 33, 93, 33}},
      {"T5_B93_I33_H7", {5, 93, 33, 7}},
      {"T4_B3_I257_H93", {4, 3, 257, 93}},
      {"T3_B7_I33_H257", {3, 7, 33, 257}},
      {"T100_B1_I3_H7", {100, 1, 3, 7}},
      {"T50_B3_I7_H33_dropout", {50, 3, 7, 33}, 0.3f, 0.2f},
      {"T9_B257_I7_H3", {9, 257, 7, 3}},
      {"T6_B7_I33_H33_dropout", {6, 7, 33, 33}, 0.5f, 0.4f},
  };
}

// Shapes of the LSTM's fused step kernels (forward: H % 8 == 0; backward: H % 32 == 0), with
// batch tails (B not a multiple of the tile's 8 rows), B = 1 and dropout; each also with the
// fused kernels switched off (LSTM), so that both paths of the layer meet the same reference;
// the BiLSTM also with its directions' steps paired and not.
inline std::vector<RnnCase> lstm_fused_step_shapes() {
  return {{"T5_B9_I7_H8", {5, 9, 7, 8}},
          {"T2_B1_I3_H40", {2, 1, 3, 40}},
          {"T4_B3_I33_H32_dropout", {4, 3, 33, 32}, 0.3f, 0.2f},
          {"T3_B17_I5_H64", {3, 17, 5, 64}},
          {"T6_B8_I16_H96_dropout", {6, 8, 16, 96}, 0.5f, 0.4f}};
}

// The paper's sizes: T = 100, hidden 256, batch 32 and 64.
inline std::vector<RnnCase> rnn_paper_sizes() {
  return {{"paper_T100_B32_I256_H256", {100, 32, 256, 256}},
          {"paper_T100_B64_I256_H256_dropout", {100, 64, 256, 256}, 0.4f, 0.3f}};
}

// nn::WeightLayout: a recurrent layer lays its weights out again (W_ih^T and its panels, W_hh's
// gate blocks and panels) exactly when they changed. `cached` and `fresh` are two layers with
// the same parameters; run(layer) is a training-mode forward + backward that returns what it
// computed (outputs, dx, gradients), bit for bit comparable. `fresh` always runs with
// WeightLayout::enabled = false (every layout remade at every call, the behaviour before the
// record). Checked: the same bits on the first call; with unchanged weights, the same bits in
// fewer launches; after an RmsProp step (a kernel write, Buffer::mark_written) and after an
// upload of new weights (a host write), the same bits again.
template <typename Layer, typename Run>
void check_weight_layouts_follow_the_weights(Context& ctx, Layer& cached, Layer& fresh,
                                             const reference::RnnParams& other, Run run) {
  const auto run_fresh = [&] {
    nn::WeightLayout::enabled = false;
    auto out = run(fresh);
    nn::WeightLayout::enabled = true;
    return out;
  };
  EXPECT_EQ(run(cached), run_fresh()) << "first call";
  const std::uint64_t before = ctx.launch_count();
  const auto again = run(cached);
  const std::uint64_t cached_launches = ctx.launch_count() - before;
  const std::uint64_t before_fresh = ctx.launch_count();
  EXPECT_EQ(again, run_fresh()) << "unchanged weights";
  EXPECT_LT(cached_launches, ctx.launch_count() - before_fresh) << "unchanged weights were laid out again";
  nn::RmsProp opt_cached(ctx, cached.params(), 0.05f), opt_fresh(ctx, fresh.params(), 0.05f);
  opt_cached.step();
  opt_fresh.step();
  EXPECT_EQ(run(cached), run_fresh()) << "after an optimizer step";
  upload_params(cached, other);
  upload_params(fresh, other);
  EXPECT_EQ(run(cached), run_fresh()) << "after an upload of other weights";
}

inline std::string case_name(const ::testing::TestParamInfo<RnnCase>& info) { return info.param.name; }

using gesturecl::device_masks;
using gesturecl::grad_tolerance;
using gesturecl::random_rnn_params;
using gesturecl::upload_params;
// How a recurrent layer runs its time steps (nn::Lstm::steps, nn::Gru::steps).
using Steps = Context::RecurrentSteps;

// A context on the tests' device whose SIMT steps stage the recurrent product in local memory
// (RNN_SIMT_LOCAL=1, the tuning's gemm.simt_local = 1; the default on devices with on-chip local
// memory, which PoCL's CPU device has not), so that both forms run everywhere. One per process.
inline Context& simt_staged_context() {
  static Context* ctx = [] {  // never destroyed, as test_context()
    Tuning t;
    t.set("gemm.simt_local", "1");
    return new Context(select_device_from_env(), t);
  }();
  return *ctx;
}

// Masks with elements 0 or 1/(1-p), for the finite-difference checks of the references.
inline std::vector<double> random_mask(size_t n, double p, std::uint32_t seed) {
  std::vector<double> u = random_values(n, seed, 0.0, 1.0);
  for (double& v : u) v = v < p ? 0.0 : 1.0 / (1.0 - p);
  return u;
}

inline void expect_param_grads(const nn::Recurrent& layer, const reference::RnnGrads& want,
                               Tolerance tol) {
  EXPECT_TRUE(all_close(layer.weight_ih.name + ".grad", layer.weight_ih.grad.download(), want.dw_ih, tol));
  EXPECT_TRUE(all_close(layer.weight_hh.name + ".grad", layer.weight_hh.grad.download(), want.dw_hh, tol));
  EXPECT_TRUE(all_close(layer.bias_ih.name + ".grad", layer.bias_ih.grad.download(), want.db_ih, tol));
  EXPECT_TRUE(all_close(layer.bias_hh.name + ".grad", layer.bias_hh.grad.download(), want.db_hh, tol));
}

}  // namespace gesturecl::testing
