#include "nn/layers/recurrent.hpp"

namespace gesturecl::nn {

namespace {
std::string param_name(const std::string& prefix, const char* what, bool reverse) {
  return prefix + "." + what + "_l0" + (reverse ? "_reverse" : "");
}
}  // namespace

std::string Recurrent::step_options(const Context& ctx, Context::TileUser user) {
  return ctx.tile_option(user) + (ctx.gemm_simt().local ? " -DRNN_SIMT_LOCAL=1" : " -DRNN_SIMT_LOCAL=0") +
         " -DRNN_SIMT_FWD_RPI=" + std::to_string(simt_rows_per_item(user, false)) +
         " -DRNN_SIMT_BWD_RPI=" + std::to_string(simt_rows_per_item(user, true));
}

int Recurrent::simt_rows_per_item(Context::TileUser user, bool backward) {
  if (user == Context::TileUser::Lstm && !backward) return 2;
  return 4;
}

Recurrent::SimtGrid Recurrent::simt_grid(int B, int H, int rpi, int directions) {
  const std::size_t grid_rows = (static_cast<std::size_t>(B) + rpi - 1) / rpi;  // rpi sequences a work-item
  std::size_t rows = 1;
  while (rows < grid_rows && rows < 16) rows *= 2;
  const std::size_t dims = directions > 1 ? 3 : 2;
  const Range global = dims == 3 ? Range(std::size_t(H), grid_rows, std::size_t(directions)) : Range(std::size_t(H), grid_rows);
  const Range local = dims == 3 ? Range(std::min<std::size_t>(64, 256 / rows), rows, 1)
                                : Range(std::min<std::size_t>(64, 256 / rows), rows);
  return {global, local};
}

Recurrent::Recurrent(Context& ctx, const std::string& prefix, int input_size, int hidden_size,
                     int gates, bool reverse)
    : weight_ih(ctx, param_name(prefix, "weight_ih", reverse), {gates * hidden_size, input_size}),
      weight_hh(ctx, param_name(prefix, "weight_hh", reverse), {gates * hidden_size, hidden_size}),
      bias_ih(ctx, param_name(prefix, "bias_ih", reverse), {gates * hidden_size}),
      bias_hh(ctx, param_name(prefix, "bias_hh", reverse), {gates * hidden_size}),
      ctx_(ctx),
      gemm_(ctx),
      ops_(ctx),
      drop_(ctx),
      init_state_(ctx, {"rnn.cl"}, "rnn_init_state"),
      state_grad_(ctx, {"rnn.cl"}, "rnn_state_grad"),
      I_(input_size),
      H_(hidden_size),
      G_(gates),
      reverse_(reverse),
      w_ih_t_(ctx, static_cast<size_t>(gates) * hidden_size * input_size),
      w_hh_t_(ctx, static_cast<size_t>(gates) * hidden_size * hidden_size),
      w_ih_panels_(ctx, 1),
      input_mask_(ctx, 1),
      recurrent_mask_(ctx, 1),
      xd_(ctx, 1),
      dxd_(ctx, 1),
      proj_(ctx, 1),
      h_n_(ctx, 1) {
  if (input_size <= 0 || hidden_size <= 0) {
    throw BackendError(prefix + ": input and hidden sizes must be positive");
  }
  gemm_.logged = false;  // its products are inside the RNN passes RecurrentCallLog records
}

void Recurrent::begin_forward(const Buffer<float>& x, int T, int B, bool train, RngKey key,
                              bool transpose_hh) {
  if (T <= 0 || B <= 0) throw BackendError("recurrent forward: T and B must be positive");
  if (x.size() < static_cast<size_t>(T) * B * I_) {
    throw BackendError("recurrent forward: x holds " + std::to_string(x.size()) +
                       " values, fewer than T*B*I = " + std::to_string(size_t(T) * B * I_));
  }
  T_ = T;
  B_ = B;
  x_ = &x;
  RecurrentCallLog::record({G_, T, B, I_, H_, false});
  const int GH = G_ * H_;
  if (w_ih_t_layout_.remake(weight_ih.value, kTransposed)) {
    ops_.transpose(w_ih_t_, weight_ih.value, GH, I_);
  }
  if (transpose_hh && w_hh_t_layout_.remake(weight_hh.value, kTransposed)) {
    ops_.transpose(w_hh_t_, weight_hh.value, GH, H_);
  }

  use_input_mask_ = train && dropout.input > 0.0f;
  use_recurrent_mask_ = train && dropout.recurrent > 0.0f;
  xin_ = &x;
  if (use_input_mask_) {
    ensure_size(ctx_, input_mask_, size_t(B) * I_);
    ensure_size(ctx_, xd_, size_t(T) * B * I_);
    drop_.mask(input_mask_, B * I_, dropout.input, key);
    drop_.apply_seq(xd_, x, input_mask_, T, B * I_);
    xin_ = &xd_;
  }
  if (use_recurrent_mask_) {
    ensure_size(ctx_, recurrent_mask_, size_t(B) * H_);
    drop_.mask(recurrent_mask_, B * H_, dropout.recurrent, RngKey{key.seed, key.step, key.tensor + 1});
  }
  ensure_size(ctx_, proj_, size_t(T) * B * GH);
  ensure_size(ctx_, h_n_, size_t(B) * H_);
  if (gemm_.packs_b(T * B, GH, I_)) {  // the panels of W_ih^T, kept while W_ih is unchanged
    keep_panels(w_ih_panels_, w_ih_panels_layout_, weight_ih.value, {&w_ih_t_, 0, GH}, I_, GH);
    gemm_.run_packed(T * B, GH, I_, 1.0f, {xin_, 0, I_}, w_ih_panels_, 0.0f, {&proj_, 0, GH},
                     &bias_ih.value);
    return;
  }
  gemm_.run(GemmForm::NN, T * B, GH, I_, 1.0f, {xin_, 0, I_}, {&w_ih_t_, 0, GH}, 0.0f,
            {&proj_, 0, GH}, &bias_ih.value);
}

void Recurrent::keep_panels(Buffer<float>& panels, WeightLayout& layout, const Buffer<float>& weight,
                            MatView B, int K, int N) {
  if (panels.size() < size_t(K) * N) {
    panels = Buffer<float>(ctx_, size_t(K) * N);
    layout.forget();
  }
  if (layout.remake(weight, 0)) gemm_.pack_panels(panels, B, K, N);
}

void Recurrent::finish_backward(const Buffer<float>& d_proj, const Buffer<float>& d_rec,
                                const Buffer<float>& hd, Buffer<float>* dx, bool accumulate_dx,
                                int rec_equal_cols) {
  const int GH = G_ * H_, TB = T_ * B_;
  const bool d_wih = !weight_ih.frozen, d_whh = !weight_hh.frozen;
  const bool d_bih = !bias_ih.frozen, d_bhh = !bias_hh.frozen;
  RecurrentCallLog::record({G_, T_, B_, I_, H_, true, d_wih || d_whh});
  const int first_prev = (reverse_ ? 1 : 0) * B_ * H_;
  if (&d_proj == &d_rec) {  // LSTM: both weight gradients from one transpose of dG
    if (d_wih || d_whh) {
      const MatView dg_t = gemm_.transposed({&d_proj, 0, GH}, TB, GH);
      if (d_wih) {
        gemm_.run(GemmForm::NN, GH, I_, TB, 1.0f, dg_t, {xin_, 0, I_}, 1.0f, {&weight_ih.grad, 0, I_});
      }
      if (d_whh) {
        gemm_.run(GemmForm::NN, GH, H_, TB, 1.0f, dg_t, {&hd, first_prev, H_}, 1.0f,
                  {&weight_hh.grad, 0, H_});
      }
    }
  } else {
    // Where d_rec's first S = rec_equal_cols columns are d_proj's (the GRU), d_rec^T is
    // d_proj^T, already made for dW_ih, with its last GH - S rows transposed from d_rec over it
    // (after dW_ih's product read them: queue order): one transpose of (T*B, GH) and one of
    // (T*B, GH - S) instead of two of (T*B, GH).
    if (d_wih) {
      const MatView dp_t = gemm_.transposed({&d_proj, 0, GH}, TB, GH);
      gemm_.run(GemmForm::NN, GH, I_, TB, 1.0f, dp_t, {xin_, 0, I_}, 1.0f, {&weight_ih.grad, 0, I_});
    }
    if (d_whh) {
      const int S = d_wih ? rec_equal_cols : 0;
      const MatView dr_t = S > 0 ? gemm_.transposed_block({&d_rec, S, GH}, TB, GH - S, S)
                                 : gemm_.transposed({&d_rec, 0, GH}, TB, GH);
      gemm_.run(GemmForm::NN, GH, H_, TB, 1.0f, dr_t, {&hd, first_prev, H_}, 1.0f,
                {&weight_hh.grad, 0, H_});
    }
  }
  if (&d_proj == &d_rec && d_bih && d_bhh) {  // LSTM: both biases see the same gate gradients
    ops_.sum_rows(bias_ih.grad, d_proj, TB, GH, 1.0f, &bias_hh.grad);
  } else {
    if (d_bih) ops_.sum_rows(bias_ih.grad, d_proj, TB, GH, 1.0f);
    if (d_bhh) ops_.sum_rows(bias_hh.grad, d_rec, TB, GH, 1.0f);
  }
  if (dx == nullptr) return;
  if (use_input_mask_) {
    ensure_size(ctx_, dxd_, size_t(TB) * I_);
    gemm_.run(GemmForm::NN, TB, I_, GH, 1.0f, {&d_proj, 0, GH}, {&weight_ih.value, 0, I_}, 0.0f,
              {&dxd_, 0, I_});
    drop_.apply_seq(*dx, dxd_, input_mask_, T_, B_ * I_, accumulate_dx);
  } else {
    gemm_.run(GemmForm::NN, TB, I_, GH, 1.0f, {&d_proj, 0, GH}, {&weight_ih.value, 0, I_},
              accumulate_dx ? 1.0f : 0.0f, {dx, 0, I_});
  }
}

}  // namespace gesturecl::nn
