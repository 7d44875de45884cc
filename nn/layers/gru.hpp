// GRU layer over whole sequences in PyTorch's form (kernels/gru.cl + gemm.cl): gate order
// r, z, n; n = tanh(W_in x + b_in + r * (W_hn h + b_hn)); h' = (1 - z) n + z h. One recurrent
// GEMM per step. Keras dropout (nn/layers/recurrent.hpp). Launches per forward: 2 transposes + 1 input
// GEMM + T x (recurrent GEMM + pointwise) + 2, plus 2-3 for dropout. With fused steps (Gru::steps)
// each step is one launch: in the CPU shape gru_forward_step does the recurrent product and the
// pointwise update of its tile where H % 16 == 0, gru_backward_step the backward's where
// H % 32 == 0; in the SIMT shape gru_forward_step_simt and gru_backward_step_simt, at any H.
#pragma once

#include "nn/layers/recurrent.hpp"

namespace gesturecl::nn {

class Gru : public Recurrent {
 public:
  Gru(Context& ctx, const std::string& prefix, int input_size, int hidden_size,
      bool reverse = false);

  // x (T, B, I) -> out (T, B, out.ld) columns [out.col, out.col + H); h0 (B, H) may be null.
  void forward(const Buffer<float>& x, int T, int B, SeqView out, const Buffer<float>* h0,
               bool train, RngKey key = {});

  // dout (T, B, ld) columns [col, col + H) (null buffer: none); dh_n (B, H) may be null.
  // Accumulates parameter gradients; writes (or adds) dx (T, B, I); writes dh0 if not null.
  void backward(SeqView dout, const Buffer<float>* dh_n, Buffer<float>* dx, bool accumulate_dx,
                Buffer<float>* dh0 = nullptr);

  // How the time steps run (Context::RecurrentSteps): Fused, the CPU shape's fused steps where
  // H allows them (above), else the pairs; Simt, the SIMT shape's at any H; Gemm, the GEMM +
  // pointwise pairs. Made from the context's recurrent_steps (the device's family, or its
  // tuning's gru.steps); tests compare the three, benchmarks measure them.
  Context::RecurrentSteps steps;
  // Under B = 4 in the CPU shape the forward runs many steps a launch (gru_forward_steps, one
  // work-item; the same bits as a launch a step): at most this many (0: as many as llvmpipe's
  // loop budget allows with a margin, 31 at H 256 and B 1; 1: gru_forward_step a launch a step, as tests and
  // benchmarks compare).
  int max_steps_per_launch = 0;

 private:
  bool simt() const { return steps == Context::RecurrentSteps::Simt; }
  bool fused_forward() const { return simt() || (steps == Context::RecurrentSteps::Fused && H_ % 16 == 0); }
  bool fused_backward() const { return simt() || (steps == Context::RecurrentSteps::Fused && H_ % 32 == 0); }
  Kernel forward_pointwise_, backward_pointwise_, gate_blocks_, forward_step_;
  Kernel forward_step_rows4_;  // gru_forward_step built for four rows a work-item (B < 8)
  Kernel forward_step_row_;    // and for one (B < 4)
  Kernel forward_steps_row_;   // gru_forward_steps: many one-row steps a launch, one work-item (B < 4)
  Kernel backward_step_;       // gru_backward_step (H % 32 == 0)
  Kernel forward_step_simt_, backward_step_simt_;
  Buffer<float> hr_;                // (T, B, 3H): W_hh h_{t-1} + b_hh per step
  Buffer<float> hs_, hd_;           // (T+1, B, H) state slots: hidden state, its dropped copy
  Buffer<float> d_proj_, d_rec_, carry_, dhrec_;
  // W_hh (3H, H) as H / 32 column panels of (3H, 32) for the backward's per-step product
  // dh_rec = dG_rec W_hh (gru_backward_step, or Gemm::run_packed unfused), where H % 32 == 0;
  // made when W_hh changed.
  Buffer<float> w_hh_panels_;
  WeightLayout w_hh_panels_layout_;
};

}  // namespace gesturecl::nn
