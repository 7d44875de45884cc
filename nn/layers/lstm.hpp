// LSTM and bidirectional LSTM layers over whole sequences (kernels/lstm.cl + gemm.cl).
// PyTorch's gate order (i, f, g, o) and bias layout (bias_ih + bias_hh); Keras dropout
// (nn/layers/recurrent.hpp). Launches per forward: 2 transposes + 1 input GEMM + T x (recurrent GEMM +
// pointwise) + 3 (initial state, final-state copies), plus 2-3 for dropout; the host never waits
// inside the time loop. With fused steps each step is one launch instead of two: the recurrent
// product and the pointwise update of a tile in the CPU shape (lstm_forward_step, H % 8 == 0),
// or of a work-item's sequence and unit in the SIMT shape (lstm_forward_step_simt; Lstm::steps).
#pragma once

#include "nn/layers/recurrent.hpp"

namespace gesturecl::nn {

class Lstm : public Recurrent {
 public:
  // prefix names the parameters: "<prefix>.weight_ih_l0" etc.
  Lstm(Context& ctx, const std::string& prefix, int input_size, int hidden_size,
       bool reverse = false);

  // x (T, B, I) -> out (T, B, out.ld) columns [out.col, out.col + H). h0, c0 (B, H) may be null
  // (zeros). train switches dropout on; key seeds its masks.
  void forward(const Buffer<float>& x, int T, int B, SeqView out, const Buffer<float>* h0,
               const Buffer<float>* c0, bool train, RngKey key = {});

  // Gradients of the loss w.r.t. the outputs: dout (T, B, ld) columns [col, col + H) (null
  // buffer: none), dh_n and dc_n (B, H) w.r.t. the final state (null: none). Accumulates the
  // parameter gradients; writes (or, with accumulate_dx, adds) dx (T, B, I), and writes dh0 and
  // dc0 (B, H) when they are not null.
  void backward(SeqView dout, const Buffer<float>* dh_n, const Buffer<float>* dc_n,
                Buffer<float>* dx, bool accumulate_dx, Buffer<float>* dh0 = nullptr,
                Buffer<float>* dc0 = nullptr);

  // How the time steps run (Context::RecurrentSteps): Fused, one launch per forward step where
  // H % 8 == 0 (kernels/lstm.cl, lstm_forward_step) and per backward step where H % 32 == 0
  // (lstm_backward_step), else the pairs; Simt, one launch per step at any H
  // (lstm_forward_step_simt, lstm_backward_step_simt); Gemm, the GEMM + pointwise pairs. Made
  // from the context's recurrent_steps (the device's family, or its tuning's lstm.steps); tests
  // compare the three, benchmarks measure them.
  Context::RecurrentSteps steps;

  // Whether one work-item of lstm_backward_step stays within kWorkItemLoopBudget at width H:
  // its product loops over K = 4H once in the wide form, four times in the passes form (four
  // 4 x 16 passes), then 24 times over its rows. In the passes form H = 4096 (the config's
  // width cap) would loop 65,564 times, so the widest layers take the unfused steps there.
  static bool backward_step_fits(int H, bool wide_vectors) {
    return (wide_vectors ? 4L : 16L) * H + 28 <= kWorkItemLoopBudget;
  }

  // Final cell state (B, H) of the last forward.
  const Buffer<float>& c_n() const { return c_n_; }

  // The step API: the passes in parts, so that a layer running two LSTMs together (BiLstm)
  // launches their fused steps of the same index as one: lstm_forward_step and
  // lstm_backward_step take two argument sets and a tail (kernels/lstm.cl; the set sizes are
  // checked against CL_KERNEL_NUM_ARGS when the layer is made), the launch's dimension 2 picks
  // a set, and a single LSTM uses set 0 alone. A caller runs begin, then per step the
  // step_args of each direction into one kernel and its tail, then end.
  static constexpr cl_uint kForwardStepArgs = 12, kBackwardStepArgs = 16;
  Kernel& forward_step_kernel() { return simt() ? forward_step_simt_ : forward_step_; }
  Kernel& backward_step_kernel() { return simt() ? backward_step_simt_ : backward_step_; }
  // The work-items of the fused steps for `directions` (1, or 2 for a BiLstm's pair).
  struct StepRange {
    Range global, local;
  };
  StepRange forward_step_range(int directions) const;
  StepRange backward_step_range(int directions) const;
  int time_steps() const { return T_; }  // T of the last forward
  int batch() const { return B_; }       // B of the last forward
  bool fused_forward() const { return simt() || (steps == Context::RecurrentSteps::Fused && H_ % 8 == 0); }
  bool fused_backward() const {
    return simt() || (steps == Context::RecurrentSteps::Fused && H_ % 32 == 0 &&
                      backward_step_fits(H_, ctx_.wide_tile(Context::TileUser::Lstm)));
  }
  // Everything before the time loop (transposes, masks, input projection, initial state, the
  // fused step's weight panels).
  void forward_begin(const Buffer<float>& x, int T, int B, const Buffer<float>* h0,
                     const Buffer<float>* c0, bool train, RngKey key);
  // Processing step s: argument set `set` of lstm_forward_step in k (fused), or the GEMM and
  // the pointwise kernel (unfused).
  void forward_step_args(Kernel& k, cl_uint set, int s, SeqView out);
  void forward_end(SeqView out);  // the final states
  void backward_begin(const Buffer<float>* dc_n);
  void backward_step_args(Kernel& k, cl_uint set, int s, SeqView dout, const Buffer<float>* dh_n);
  void backward_end(Buffer<float>* dx, bool accumulate_dx, Buffer<float>* dh0, Buffer<float>* dc0);

 private:
  void forward_unfused_step(int s, SeqView out);
  void backward_unfused_step(int s, SeqView dout, const Buffer<float>* dh_n);

  bool simt() const { return steps == Context::RecurrentSteps::Simt; }
  // The CPU shape's work-items: (row groups, H / units_per_item, directions).
  Range step_items(int units_per_item, int directions) const;
  Kernel forward_pointwise_, backward_pointwise_, gate_blocks_, forward_step_, backward_step_;
  Kernel forward_step_simt_, backward_step_simt_;
  Buffer<float> cs_, hd_;           // (T+1, B, H) state slots: cell state, dropped hidden state
  Buffer<float> d_gates_, dc_carry_, dhrec_, c_n_;
  Buffer<float> w_hh_panels_;       // W_hh in Gemm::pack_panels' layout, for lstm_backward_step
  WeightLayout w_hh_panels_layout_;  // made only when W_hh changed (nn::WeightLayout)
};

// Forward and reverse LSTM over the same input, outputs concatenated per step: out (T, B, 2H)
// with the forward direction in columns [0, H) and the reverse one in [H, 2H); parameters as
// PyTorch's bidirectional LSTM ("<prefix>.weight_ih_l0" and "<prefix>.weight_ih_l0_reverse").
// The reverse direction uses RNG tensor ids key.tensor + 2 and + 3. With fused steps, step s of
// both directions is one launch (twice the work-items, half the launches); the results are
// those of the two directions run one after the other, bit for bit.
class BiLstm {
 public:
  BiLstm(Context& ctx, const std::string& prefix, int input_size, int hidden_size);

  void forward(const Buffer<float>& x, int T, int B, Buffer<float>& out, bool train,
               RngKey key = {});
  // dout (T, B, 2H) may be null; dh_n_fwd / dh_n_rev (B, H) are the gradients w.r.t. each
  // direction's final state (null: none). dx (T, B, I) is written (or added to).
  void backward(const Buffer<float>* dout, const Buffer<float>* dh_n_fwd,
                const Buffer<float>* dh_n_rev, Buffer<float>* dx, bool accumulate_dx = false);

  std::vector<Param*> params();
  // Both directions' fused steps of the same index in one launch; false runs the directions one
  // after the other (tests compare the two, bit for bit; benchmarks measure both).
  bool paired_steps = true;
  Lstm& forward_direction() { return fwd_; }
  Lstm& reverse_direction() { return rev_; }
  void set_dropout(RnnDropout d) { fwd_.dropout = d; rev_.dropout = d; }

 private:
  Lstm fwd_, rev_;
};

}  // namespace gesturecl::nn
