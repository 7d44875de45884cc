#include "nn/layers/gru.hpp"

namespace gesturecl::nn {


Gru::Gru(Context& ctx, const std::string& prefix, int input_size, int hidden_size, bool reverse)
    : Recurrent(ctx, prefix, input_size, hidden_size, 3, reverse),
      forward_pointwise_(ctx, {"rnn.cl", "gru.cl"}, "gru_forward_pointwise", step_options(ctx, Context::TileUser::Gru)),
      backward_pointwise_(ctx, {"rnn.cl", "gru.cl"}, "gru_backward_pointwise", step_options(ctx, Context::TileUser::Gru)),
      gate_blocks_(ctx, {"rnn.cl", "gru.cl"}, "gru_gate_blocks", step_options(ctx, Context::TileUser::Gru)),
      forward_step_(ctx, {"rnn.cl", "gru.cl"}, "gru_forward_step", step_options(ctx, Context::TileUser::Gru) + " -DGRU_STEP_ROWS=8"),
      forward_step_rows4_(ctx, {"rnn.cl", "gru.cl"}, "gru_forward_step", step_options(ctx, Context::TileUser::Gru) + " -DGRU_STEP_ROWS=4"),
      forward_step_row_(ctx, {"rnn.cl", "gru.cl"}, "gru_forward_step", step_options(ctx, Context::TileUser::Gru) + " -DGRU_STEP_ROWS=1"),
      forward_steps_row_(ctx, {"rnn.cl", "gru.cl"}, "gru_forward_steps", step_options(ctx, Context::TileUser::Gru) + " -DGRU_STEP_ROWS=1"),
      backward_step_(ctx, {"rnn.cl", "gru.cl"}, "gru_backward_step", step_options(ctx, Context::TileUser::Gru)),
      forward_step_simt_(ctx, {"rnn.cl", "gru.cl"}, "gru_forward_step_simt", step_options(ctx, Context::TileUser::Gru)),
      backward_step_simt_(ctx, {"rnn.cl", "gru.cl"}, "gru_backward_step_simt", step_options(ctx, Context::TileUser::Gru)),
      hr_(ctx, 1), hs_(ctx, 1), hd_(ctx, 1), d_proj_(ctx, 1), d_rec_(ctx, 1), carry_(ctx, 1),
      dhrec_(ctx, 1), w_hh_panels_(ctx, 1) {
  steps = ctx.recurrent_steps(Context::TileUser::Gru);  // the tuning's gru.steps, else the family's
  // The fused steps' arguments by name, in the order forward() and backward() bind them; the
  // SIMT steps read W_hh^T (Wt) and W_hh (Whh) instead of gate blocks and column panels.
  for (Kernel* k : {&forward_step_, &forward_step_rows4_, &forward_step_row_, &forward_step_simt_}) {
    k->expect_arg_names(0, {k == &forward_step_simt_ ? "Wt" : "Wb", "XP", "xp_off", "HR", "bias_hh", "hs", "hd",
                            "h_prev_off", "h_off", "mask_h", "out", "out_off", "ld_out", "B", "H"});
  }
  forward_steps_row_.expect_arg_names(0, {"Wb", "XP", "HR", "bias_hh", "hs", "hd", "mask_h", "out", "out_col", "ld_out",
                                          "B", "H", "t0", "steps", "reverse"});
  for (Kernel* k : {&backward_step_, &backward_step_simt_}) {
    k->expect_arg_names(0, {k == &backward_step_simt_ ? "Whh" : "Wp", "dHR", "next_off", "has_next", "xp_off", "XP",
                            "HR", "hs", "h_prev_off", "dH", "dh_off", "ld_dh", "dhrec", "mask_h", "carry", "dXP",
                            "B", "H"});
  }
}

void Gru::forward(const Buffer<float>& x, int T, int B, SeqView out, const Buffer<float>* h0,
                  bool train, RngKey key) {
  const bool fused = fused_forward();
  // The CPU shape's fused step reads W_hh in gate blocks, the SIMT shape's and the GEMM W_hh^T.
  begin_forward(x, T, B, train, key, !fused || simt());
  const int H = H_, BH = B * H, G3 = 3 * H;
  ensure_size(ctx_, hr_, size_t(T) * B * G3);
  ensure_size(ctx_, hs_, size_t(T + 1) * BH);
  ensure_size(ctx_, hd_, size_t(T + 1) * BH);
  const Buffer<float>* mask_h = recurrent_mask();
  init_state_.args(hs_, initial_slot() * BH, hd_, initial_slot() * BH, nullptr, 0, h0, nullptr,
                   mask_h, BH)
      .launch(BH, 64);
  if (fused && simt()) {
    const SimtGrid grid = simt_grid(B, H, simt_rows_per_item(Context::TileUser::Gru, false));
    for (int s = 0; s < T; ++s) {
      const int t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
      forward_step_simt_
          .args(w_hh_t_, proj_, t * B * G3, hr_, bias_hh.value, hs_, hd_, prev * BH, slot * BH,
                mask_h, *out.buffer, t * B * out.ld + out.col, out.ld, B, H)
          .launch(grid.global, grid.local);
    }
  } else if (fused) {
    if (w_hh_t_layout_.remake(weight_hh.value, kGateBlocks)) {
      gate_blocks_.args(w_hh_t_, weight_hh.value, H).launch(Range(H, H, 3), Range(std::min(H, 64), 1, 1));
    }
    // One work-item per 16 units x 8 sequences (4 when B < 8, 1 when B < 4), in work-groups of
    // one (as the LSTM's step). Eight rows instead of four read each panel of W_hh half as
    // often: the step at H 256 took 119 us instead of 141 at B 32, 228 instead of 265 at B 64
    // (medians of five alternating runs of the kernel). The batch's groups are dimension 0, as
    // the LSTM's (Lstm::step_items): the forward at T 100 took 19.4 ms instead of 22.7 at B 32,
    // 37.9 instead of 43.7 at B 64 (minima of five alternating runs).
    const int rows = B < 4 ? 1 : B < 8 ? 4 : 8;
    Kernel& step = rows == 1 ? forward_step_row_ : rows == 4 ? forward_step_rows4_ : forward_step_;
    const Range step_items((static_cast<std::size_t>(B) + rows - 1) / rows, H / 16), step_local(1, 1);
    // Under B = 4: many steps a launch, one work-item (gru_forward_steps; kernels/gru.cl says
    // why it is correct), within half llvmpipe's loop budget by the source's count of trips: the
    // compiled code makes more (at H 256, B 1, 62 steps a launch ended early there, 61 did not).
    const int budget = int(kWorkItemLoopBudget / 2 / (long(B) * (H / 16) * (H / 4 + 1) + B + 1));
    const int per_launch = max_steps_per_launch > 0 ? std::min(max_steps_per_launch, budget) : budget;
    const bool many = rows == 1 && per_launch > 1;
    for (int s0 = 0; many && s0 < T; s0 += per_launch) {
      const int n = std::min(per_launch, T - s0);
      forward_steps_row_
          .args(w_hh_t_, proj_, hr_, bias_hh.value, hs_, hd_, mask_h, *out.buffer, out.col, out.ld, B, H, time_of(s0),
                n, reverse_ ? 1 : 0)
          .launch(Range(1), Range(1));
    }
    for (int s = 0; s < T && !many; ++s) {
      const int t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
      step
          .args(w_hh_t_, proj_, t * B * G3, hr_, bias_hh.value, hs_, hd_, prev * BH, slot * BH,
                mask_h, *out.buffer, t * B * out.ld + out.col, out.ld, B, H)
          .launch(step_items, step_local);
    }
  }
  const Range items(H, B), local(std::min(H, 64), 1);
  for (int s = 0; s < T && !fused; ++s) {
    const int t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
    gemm_.run(GemmForm::NN, B, G3, H, 1.0f, {&hd_, prev * BH, H}, {&w_hh_t_, 0, G3}, 0.0f,
              {&hr_, t * B * G3, G3}, &bias_hh.value);
    forward_pointwise_
        .args(proj_, t * B * G3, hr_, hs_, prev * BH, slot * BH, hd_, mask_h, *out.buffer,
              t * B * out.ld + out.col, out.ld, B, H)
        .launch(items, local);
  }
  ops_.copy_block(h_n_, 0, H, hs_, slot_of(last_time()) * BH, H, B, H);
}

void Gru::backward(SeqView dout, const Buffer<float>* dh_n, Buffer<float>* dx, bool accumulate_dx,
                   Buffer<float>* dh0) {
  const int T = T_, B = B_, H = H_, BH = B * H, G3 = 3 * H;
  if (x_ == nullptr) throw BackendError("Gru::backward before forward");
  ensure_size(ctx_, d_proj_, size_t(T) * B * G3);
  ensure_size(ctx_, d_rec_, size_t(T) * B * G3);
  ensure_size(ctx_, carry_, size_t(BH));
  ensure_size(ctx_, dhrec_, size_t(BH));
  if (dh_n) ops_.copy_block(carry_, 0, H, *dh_n, 0, H, B, H);
  else ops_.fill(carry_, BH, 0.0f);
  const Buffer<float>* mask_h = recurrent_mask();
  // The step's product reads W_hh from column panels where H % 32 == 0, so that a work-item
  // streams its 32 columns contiguously instead of 128 bytes of rows 4H bytes apart.
  const bool panels = H % Gemm::kColsPerItem == 0 && !simt();  // (the SIMT step reads W_hh itself)
  if (panels) {
    keep_panels(w_hh_panels_, w_hh_panels_layout_, weight_hh.value, {&weight_hh.value, 0, H}, G3, H);
  }
  const auto recurrent_product = [&](int t) {  // dhrec = dHR_t W_hh
    if (panels) {
      gemm_.run_packed(B, H, G3, 1.0f, {&d_rec_, t * B * G3, G3}, w_hh_panels_, 0.0f, {&dhrec_, 0, H});
    } else {
      gemm_.run(GemmForm::NN, B, H, G3, 1.0f, {&d_rec_, t * B * G3, G3}, {&weight_hh.value, 0, H},
                0.0f, {&dhrec_, 0, H});
    }
  };
  if (fused_backward()) {
    // One launch per step: the product through step t+1's recurrent weights and step t's
    // update (gru_backward_step, work-items of 32 units x 8 sequences in work-groups of one,
    // the batch's groups first, as the forward's; or gru_backward_step_simt, one per sequence
    // and unit).
    const SimtGrid grid = simt_grid(B, H, simt_rows_per_item(Context::TileUser::Gru, true));
    const Range step_items = simt() ? grid.global : Range((static_cast<std::size_t>(B) + 7) / 8, H / 32);
    const Range step_local = simt() ? grid.local : Range(1, 1);
    Kernel& step = simt() ? backward_step_simt_ : backward_step_;
    for (int s = T - 1; s >= 0; --s) {
      const int t = time_of(s), prev = prev_slot_of(t);
      const bool first = s == T - 1;
      step
          .args(simt() ? weight_hh.value : w_hh_panels_, d_rec_, first ? 0 : time_of(s + 1) * B * G3, first ? 0 : 1,
                t * B * G3, proj_, hr_, hs_, prev * BH, dout.buffer, t * B * dout.ld + dout.col,
                dout.ld, dhrec_, mask_h, carry_, d_proj_, B, H)
          .launch(step_items, step_local);
    }
    if (dh0) recurrent_product(time_of(0));  // the gradient through the first step's product
  } else {
    const Range items(H, B), local(std::min(H, 64), 1);
    for (int s = T - 1; s >= 0; --s) {
      const int t = time_of(s), prev = prev_slot_of(t);
      backward_pointwise_
          .args(proj_, t * B * G3, hr_, hs_, prev * BH, dout.buffer, t * B * dout.ld + dout.col,
                dout.ld, s == T - 1 ? nullptr : &dhrec_, mask_h, carry_, d_proj_, d_rec_, B, H)
          .launch(items, local);
      if (s > 0 || dh0) recurrent_product(t);
    }
  }
  if (dh0) state_grad_.args(*dh0, carry_, dhrec_, mask_h, BH).launch(BH, 64);
  // dHR's r and z columns are dXP's (gru_backward_pointwise and gru_backward_step write both).
  finish_backward(d_proj_, d_rec_, hd_, dx, accumulate_dx, 2 * H);
}

}  // namespace gesturecl::nn
