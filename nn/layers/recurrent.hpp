// What the LSTM and the GRU share: PyTorch-layout parameters, Keras-style dropout masks, the
// input projection of the whole sequence, the state slots, and the parameter and input
// gradients after the backward time loop. nn/layers/lstm.hpp and nn/layers/gru.hpp add the time loops.
//
// Layout: x (T, B, I); outputs written into a caller's (T, B, ld) buffer at column offset col
// (a BiLSTM writes its two directions into the halves of one buffer). Parameters as PyTorch:
// weight_ih (G*H, I), weight_hh (G*H, H), bias_ih (G*H), bias_hh (G*H), names
// "<prefix>.weight_ih_l0" ("..._reverse" for the reverse direction).
//
// Dropout as Keras defines it for recurrent layers: in training, one mask per sequence and unit,
// fixed over all time steps, multiplies x_t (input dropout) and h_{t-1} (recurrent dropout)
// before the products. A layer uses the RNG tensor ids key.tensor (input) and key.tensor + 1
// (recurrent).
//
// forward() keeps a reference to x for backward(): x must stay alive and unchanged until then.
#pragma once

#include <string>
#include <vector>

#include "nn/layers/dropout.hpp"
#include "nn/ops/gemm.hpp"
#include "nn/layers/param.hpp"
#include "nn/ops/tensor_ops.hpp"

namespace gesturecl::nn {

// A (T, B, ld) sequence buffer and the column where a layer's H values start.
struct SeqView {
  const Buffer<float>* buffer = nullptr;
  int ld = 0;
  int col = 0;
};

struct RnnDropout {
  float input = 0.0f;      // drop probability of x_t
  float recurrent = 0.0f;  // drop probability of h_{t-1}
};

// The shapes of the recurrent layers' passes while a RecurrentCallLog lives (process-wide, one
// log at a time): one entry per forward (backward = false) and per backward of one direction.
// The benchmarks' lower-bound peer of a whole training step sums oneDNN's time for the same
// passes (bench/training_step_bench.cpp).
struct RecurrentCall {
  int gates;  // 4 LSTM, 3 GRU
  int T, B, I, H;
  bool backward;
  bool weight_grads = true;  // a backward that computed the weight gradients (not frozen)
};
using RecurrentCallLog = CallLog<RecurrentCall>;

class Recurrent {
 public:
  int input_size() const { return I_; }
  int hidden_size() const { return H_; }
  bool reverse() const { return reverse_; }
  std::vector<Param*> params() { return {&weight_ih, &weight_hh, &bias_ih, &bias_hh}; }

  Param weight_ih, weight_hh, bias_ih, bias_hh;
  RnnDropout dropout;

  // The masks of the last forward, or null when that dropout was off (inference, or p = 0).
  const Buffer<float>* input_mask() const { return use_input_mask_ ? &input_mask_ : nullptr; }
  const Buffer<float>* recurrent_mask() const {
    return use_recurrent_mask_ ? &recurrent_mask_ : nullptr;
  }
  // Final hidden state (B, H) of the last forward: after the last step processed (time T-1
  // forward, time 0 reverse).
  const Buffer<float>& h_n() const { return h_n_; }

 protected:
  Recurrent(Context& ctx, const std::string& prefix, int input_size, int hidden_size, int gates,
            bool reverse);

  // Lays out the weights (each only when it changed since: WeightLayout), draws the masks, and
  // computes proj_ = Xd W_ih^T + b_ih, (T*B, G*H).
  // transpose_hh: W_hh^T into w_hh_t_ (a layer with its own layout of it passes false).
  void begin_forward(const Buffer<float>& x, int T, int B, bool train, RngKey key,
                     bool transpose_hh = true);
  // `panels` := Gemm::pack_panels of the (K, N) matrix B, made only when `weight` (which B is
  // derived from, or is) changed since `layout` recorded it; grows `panels` when it is short.
  void keep_panels(Buffer<float>& panels, WeightLayout& layout, const Buffer<float>& weight,
                   MatView B, int K, int N);
  // The build options of a layer's programs: its register tile (Context::tile_option) and
  // whether the SIMT steps stage the product in local memory (RNN_SIMT_LOCAL, the GEMM's choice:
  // Context::gemm_simt().local).
  static std::string step_options(const Context& ctx, Context::TileUser user);
  // Sequences per work-item of the SIMT steps (the kernels' RNN_SIMT_FWD_RPI, RNN_SIMT_BWD_RPI),
  // by layer and pass: as many as the accumulators allow in AVX2's 16 registers (llvmpipe):
  // R x Q accumulators and Q weights, so 2 for the LSTM's forward (Q = 4 gates), 4 elsewhere.
  static int simt_rows_per_item(Context::TileUser user, bool backward);
  // The SIMT steps' work-items (kernels/rnn.cl, RNN_SIMT_*): a grid of (H, ceil(B / rpi),
  // directions), each work-item one unit of up to rpi sequences, in work-groups of units x rows:
  // the grid's rows rounded up to a power of two and at most RNN_SIMT_ROWS (16) down the rows,
  // and 256 work-items in all with at most RNN_SIMT_UNITS (64) along the units. Kernel::launch
  // shrinks the work-group to the kernel's largest and rounds the grid up to it; the kernel
  // derives its sequences per work-item from the grid it got (rnn_simt_rpi).
  struct SimtGrid {
    Range global, local;
  };
  static SimtGrid simt_grid(int B, int H, int rpi, int directions = 1);
  // Time of processing step s, and the state slots of time t (see kernels/rnn.cl).
  int time_of(int s) const { return reverse_ ? T_ - 1 - s : s; }
  int slot_of(int t) const { return reverse_ ? t : t + 1; }
  int prev_slot_of(int t) const { return reverse_ ? t + 1 : t; }
  int initial_slot() const { return reverse_ ? T_ : 0; }
  int last_time() const { return reverse_ ? 0 : T_ - 1; }

  // After the backward time loop: dW_ih += d_proj^T Xd, dW_hh += d_rec^T Hd_prev,
  // db_ih += colsum(d_proj), db_hh += colsum(d_rec) (each unless that parameter is frozen), and
  // dx (=, or += when accumulate) = (d_proj W_ih) * input mask. d_proj and d_rec are
  // (T*B, G*H); hd holds the slots. When d_rec's first rec_equal_cols columns equal d_proj's
  // (the GRU's r and z gradients), dW_hh's first rows come from d_proj's transpose, and only
  // the rest of d_rec is transposed.
  void finish_backward(const Buffer<float>& d_proj, const Buffer<float>& d_rec,
                       const Buffer<float>& hd, Buffer<float>* dx, bool accumulate_dx,
                       int rec_equal_cols = 0);

  Context& ctx_;
  Gemm gemm_;
  TensorOps ops_;
  Dropout drop_;
  Kernel init_state_, state_grad_;
  int I_, H_, G_;
  bool reverse_;

  int T_ = 0, B_ = 0;
  const Buffer<float>* x_ = nullptr;   // the input of the last forward
  const Buffer<float>* xin_ = nullptr; // x, or its dropped copy xd_
  bool use_input_mask_ = false, use_recurrent_mask_ = false;
  Buffer<float> w_ih_t_, w_hh_t_;      // (I, G*H), (H, G*H)
  // Made only when their weight changed (nn::WeightLayout): W_ih^T, and its panels when the input
  // projection reads panels (Gemm::packs_b); w_hh_t_ holds W_hh^T (kTransposed) or a layer's
  // own gate blocks of W_hh (kGateBlocks).
  static constexpr int kTransposed = 0, kGateBlocks = 1;
  WeightLayout w_ih_t_layout_, w_ih_panels_layout_, w_hh_t_layout_;
  Buffer<float> w_ih_panels_;
  Buffer<float> input_mask_, recurrent_mask_, xd_, dxd_;
  Buffer<float> proj_;                 // (T, B, G*H)
  Buffer<float> h_n_;                  // (B, H)
};

}  // namespace gesturecl::nn
