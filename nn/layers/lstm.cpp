#include "nn/layers/lstm.hpp"

namespace gesturecl::nn {

Lstm::Lstm(Context& ctx, const std::string& prefix, int input_size, int hidden_size, bool reverse)
    : Recurrent(ctx, prefix, input_size, hidden_size, 4, reverse),
      forward_pointwise_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_forward_pointwise", step_options(ctx, Context::TileUser::Lstm)),
      backward_pointwise_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_backward_pointwise", step_options(ctx, Context::TileUser::Lstm)),
      gate_blocks_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_gate_blocks", step_options(ctx, Context::TileUser::Lstm)),
      forward_step_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_forward_step", step_options(ctx, Context::TileUser::Lstm)),
      backward_step_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_backward_step", step_options(ctx, Context::TileUser::Lstm)),
      forward_step_simt_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_forward_step_simt", step_options(ctx, Context::TileUser::Lstm)),
      backward_step_simt_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_backward_step_simt", step_options(ctx, Context::TileUser::Lstm)),
      cs_(ctx, 1), hd_(ctx, 1), d_gates_(ctx, 1), dc_carry_(ctx, 1), dhrec_(ctx, 1), c_n_(ctx, 1),
      w_hh_panels_(ctx, static_cast<size_t>(4) * hidden_size * hidden_size) {
  steps = ctx.recurrent_steps(Context::TileUser::Lstm);  // the tuning's lstm.steps, else the family's
  // The fused steps take two direction sets and a tail (kernels/lstm.cl): the host's set sizes
  // must be the kernel's, checked against CL_KERNEL_NUM_ARGS once, here.
  const auto check = [](const Kernel& k, cl_uint set, cl_uint tail) {
    if (k.num_args() != 2 * set + tail) {
      throw BackendError("kernel " + k.name() + " takes " + std::to_string(k.num_args()) + " arguments; nn/layers/lstm.hpp "
                         "expects two sets of " + std::to_string(set) + " and " + std::to_string(tail) + " more");
    }
  };
  for (const Kernel* k : {&forward_step_, &forward_step_simt_}) check(*k, kForwardStepArgs, 4);
  for (const Kernel* k : {&backward_step_, &backward_step_simt_}) check(*k, kBackwardStepArgs, 2);
  // And by name: the order forward_step_args and backward_step_args bind them in.
  const auto named = [](const std::vector<std::string>& names, int set) {
    std::vector<std::string> out;
    for (const std::string& n : names) out.push_back(n + std::to_string(set));
    return out;
  };
  std::vector<std::string> fwd = {"Wb", "G", "g_off", "bias_hh", "cs", "c_prev_off", "c_off",
                                  "hd", "hd_prev_off", "hd_off", "mask_h", "out_off"};
  std::vector<std::string> bwd = {"Wp", "dG", "next_off", "has_next", "g_off", "Gact", "cs", "c_prev_off",
                                  "c_off", "dH", "dh_off", "ld_dh", "dh_extra", "dhrec", "mask_h", "dc_carry"};
  for (Kernel* k : {&forward_step_, &forward_step_simt_}) {
    fwd[0] = k == &forward_step_ ? "Wb" : "Wt";  // the SIMT step reads W_hh^T, not gate blocks
    for (int set = 0; set < 2; ++set) k->expect_arg_names(set * kForwardStepArgs, named(fwd, set));
    k->expect_arg_names(2 * kForwardStepArgs, {"out", "ld_out", "B", "H"});
  }
  for (Kernel* k : {&backward_step_, &backward_step_simt_}) {
    bwd[0] = k == &backward_step_ ? "Wp" : "Whh";  // and W_hh itself, not column panels
    for (int set = 0; set < 2; ++set) k->expect_arg_names(set * kBackwardStepArgs, named(bwd, set));
    k->expect_arg_names(2 * kBackwardStepArgs, {"B", "H"});
  }
}

void Lstm::forward(const Buffer<float>& x, int T, int B, SeqView out, const Buffer<float>* h0,
                   const Buffer<float>* c0, bool train, RngKey key) {
  forward_begin(x, T, B, h0, c0, train, key);
  if (fused_forward()) {
    // One launch per step; set 1 is unused (dimension 2 has one item) but must hold buffers.
    Kernel& k = forward_step_kernel();
    const StepRange range = forward_step_range(1);
    forward_step_args(k, 1, 0, out);
    for (int s = 0; s < T; ++s) {
      forward_step_args(k, 0, s, out);
      k.args_from(2 * kForwardStepArgs, *out.buffer, out.ld, B, H_).launch(range.global, range.local);
    }
  } else {
    for (int s = 0; s < T; ++s) forward_unfused_step(s, out);
  }
  forward_end(out);
}

void Lstm::forward_begin(const Buffer<float>& x, int T, int B, const Buffer<float>* h0,
                         const Buffer<float>* c0, bool train, RngKey key) {
  // The CPU shape's fused step reads W_hh in gate blocks, the SIMT shape's and the GEMM W_hh^T.
  const bool gate_blocks = fused_forward() && !simt();
  begin_forward(x, T, B, train, key, !gate_blocks);
  const int H = H_, BH = B * H;
  ensure_size(ctx_, cs_, size_t(T + 1) * BH);
  ensure_size(ctx_, hd_, size_t(T + 1) * BH);
  ensure_size(ctx_, c_n_, size_t(BH));
  init_state_.args(nullptr, 0, hd_, initial_slot() * BH, cs_, initial_slot() * BH, h0, c0,
                   recurrent_mask(), BH)
      .launch(BH, 64);
  if (gate_blocks && w_hh_t_layout_.remake(weight_hh.value, kGateBlocks)) {
    gate_blocks_.args(w_hh_t_, weight_hh.value, H).launch(Range(H, H, 4), Range(std::min(H, 64), 1, 1));
  }
}

Lstm::StepRange Lstm::forward_step_range(int directions) const {
  if (!simt()) return {step_items(8, directions), Range(1, 1, 1)};
  const int rpi = simt_rows_per_item(Context::TileUser::Lstm, false);
  const SimtGrid g = simt_grid(B_, H_, rpi, 2);  // three dimensions: the directions' sets
  return {Range(g.global.size[0], g.global.size[1], std::size_t(directions)), g.local};
}

Lstm::StepRange Lstm::backward_step_range(int directions) const {
  if (!simt()) return {step_items(32, directions), Range(1, 1, 1)};
  const int rpi = simt_rows_per_item(Context::TileUser::Lstm, true);
  const SimtGrid g = simt_grid(B_, H_, rpi, 2);
  return {Range(g.global.size[0], g.global.size[1], std::size_t(directions)), g.local};
}

Range Lstm::step_items(int units_per_item, int directions) const {
  // The CPU shape: one work-item per units_per_item units x 8 sequences, in work-groups of one: with groups of
  // 4 down the batch (as the GEMM's), the forward step took 320-430 us instead of 240-300
  // (B 64, H 256, PoCL, 2 cores; more, smaller tasks balance the two cores better).
  // The batch's groups are dimension 0, so the work-items that read the same panel of W_hh come
  // one after another (PoCL hands out work-groups in order, dimension 0 fastest) and find it in
  // cache; with the units first, each panel was read again from L3 for every group of 8
  // sequences. Minima of five alternating runs (AVX2, T 100, H 256), units first -> batch first:
  // forward 33.5 -> 29.6 ms at B 32, 61.7 -> 54.6 at B 64; forward+backward 96.8 -> 83.5 and
  // 180 -> 157; the GRU's steps likewise (Gru::forward, Gru::backward).
  return Range((static_cast<std::size_t>(B_) + 7) / 8, static_cast<std::size_t>(H_ / units_per_item),
               static_cast<std::size_t>(directions));
}

void Lstm::forward_step_args(Kernel& k, cl_uint set, int s, SeqView out) {
  const int BH = B_ * H_, t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
  k.args_from(set * kForwardStepArgs, w_hh_t_, proj_, t * B_ * 4 * H_, bias_hh.value, cs_,
              prev * BH, slot * BH, hd_, prev * BH, slot * BH, recurrent_mask(),
              t * B_ * out.ld + out.col);
}

void Lstm::forward_unfused_step(int s, SeqView out) {
  const int B = B_, H = H_, BH = B * H, G4 = 4 * H;
  const int t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
  gemm_.run(GemmForm::NN, B, G4, H, 1.0f, {&hd_, prev * BH, H}, {&w_hh_t_, 0, G4}, 1.0f,
            {&proj_, t * B * G4, G4}, &bias_hh.value);
  forward_pointwise_
      .args(proj_, t * B * G4, cs_, prev * BH, slot * BH, hd_, slot * BH, recurrent_mask(),
            *out.buffer, t * B * out.ld + out.col, out.ld, B, H)
      .launch(Range(H, B), Range(std::min(H, 64), 1));
}

void Lstm::forward_end(SeqView out) {
  const int B = B_, H = H_;
  ops_.copy_block(h_n_, 0, H, *out.buffer, last_time() * B * out.ld + out.col, out.ld, B, H);
  ops_.copy_block(c_n_, 0, H, cs_, slot_of(last_time()) * B * H, H, B, H);
}

void Lstm::backward(SeqView dout, const Buffer<float>* dh_n, const Buffer<float>* dc_n,
                    Buffer<float>* dx, bool accumulate_dx, Buffer<float>* dh0, Buffer<float>* dc0) {
  backward_begin(dc_n);
  const int T = T_;
  if (fused_backward()) {
    // One launch per step: the product through step t+1's recurrent weights and step t's
    // update (lstm_backward_step); set 1 unused, as in forward().
    Kernel& k = backward_step_kernel();
    const StepRange range = backward_step_range(1);
    backward_step_args(k, 1, T - 1, dout, dh_n);
    for (int s = T - 1; s >= 0; --s) {
      backward_step_args(k, 0, s, dout, dh_n);
      k.args_from(2 * kBackwardStepArgs, B_, H_).launch(range.global, range.local);
    }
  } else {
    for (int s = T - 1; s >= 0; --s) backward_unfused_step(s, dout, dh_n);
  }
  backward_end(dx, accumulate_dx, dh0, dc0);
}

void Lstm::backward_begin(const Buffer<float>* dc_n) {
  const int T = T_, B = B_, H = H_, BH = B * H, G4 = 4 * H;
  if (x_ == nullptr) throw BackendError("Lstm::backward before forward");
  ensure_size(ctx_, d_gates_, size_t(T) * B * G4);
  ensure_size(ctx_, dc_carry_, size_t(BH));
  ensure_size(ctx_, dhrec_, size_t(BH));
  if (dc_n) ops_.copy_block(dc_carry_, 0, H, *dc_n, 0, H, B, H);
  else ops_.fill(dc_carry_, BH, 0.0f);
  if (fused_backward() && !simt()) {  // (4H, 32) panels (the SIMT step reads W_hh itself)
    keep_panels(w_hh_panels_, w_hh_panels_layout_, weight_hh.value, {&weight_hh.value, 0, H}, G4, H);
  }
}

void Lstm::backward_step_args(Kernel& k, cl_uint set, int s, SeqView dout, const Buffer<float>* dh_n) {
  const int T = T_, B = B_, H = H_, BH = B * H, G4 = 4 * H;
  const int t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
  const bool first = s == T - 1;  // dhrec of the first step only when dh0 is wanted (backward_end)
  const int next_off = first ? 0 : time_of(s + 1) * B * G4;
  k.args_from(set * kBackwardStepArgs, simt() ? weight_hh.value : w_hh_panels_, d_gates_, next_off, first ? 0 : 1, t * B * G4,
              proj_, cs_, prev * BH, slot * BH, dout.buffer, t * B * dout.ld + dout.col, dout.ld,
              first ? dh_n : nullptr, dhrec_, recurrent_mask(), dc_carry_);
}

void Lstm::backward_unfused_step(int s, SeqView dout, const Buffer<float>* dh_n) {
  const int T = T_, B = B_, H = H_, BH = B * H, G4 = 4 * H;
  const int t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
  const bool first = s == T - 1;
  backward_pointwise_
      .args(proj_, t * B * G4, cs_, prev * BH, slot * BH, dout.buffer, t * B * dout.ld + dout.col,
            dout.ld, first ? dh_n : nullptr, first ? nullptr : &dhrec_, recurrent_mask(),
            dc_carry_, d_gates_, B, H)
      .launch(Range(H, B), Range(std::min(H, 64), 1));
  gemm_.run(GemmForm::NN, B, H, G4, 1.0f, {&d_gates_, t * B * G4, G4}, {&weight_hh.value, 0, H},
            0.0f, {&dhrec_, 0, H});
}

void Lstm::backward_end(Buffer<float>* dx, bool accumulate_dx, Buffer<float>* dh0, Buffer<float>* dc0) {
  const int B = B_, H = H_, BH = B * H, G4 = 4 * H;
  if (dh0 && fused_backward()) {  // the fused loop leaves out the first step's product
    gemm_.run(GemmForm::NN, B, H, G4, 1.0f, {&d_gates_, time_of(0) * B * G4, G4},
              {&weight_hh.value, 0, H}, 0.0f, {&dhrec_, 0, H});
  }
  if (dh0) state_grad_.args(*dh0, nullptr, dhrec_, recurrent_mask(), BH).launch(BH, 64);
  if (dc0) ops_.copy_block(*dc0, 0, H, dc_carry_, 0, H, B, H);
  finish_backward(d_gates_, d_gates_, hd_, dx, accumulate_dx);
}

BiLstm::BiLstm(Context& ctx, const std::string& prefix, int input_size, int hidden_size)
    : fwd_(ctx, prefix, input_size, hidden_size, false),
      rev_(ctx, prefix, input_size, hidden_size, true) {}

void BiLstm::forward(const Buffer<float>& x, int T, int B, Buffer<float>& out, bool train,
                     RngKey key) {
  const int H = fwd_.hidden_size();
  const SeqView out_f{&out, 2 * H, 0}, out_r{&out, 2 * H, H};
  const RngKey key_r{key.seed, key.step, key.tensor + 2};
  if (!paired_steps || fwd_.steps != rev_.steps || !fwd_.fused_forward() || !rev_.fused_forward()) {
    fwd_.forward(x, T, B, out_f, nullptr, nullptr, train, key);
    rev_.forward(x, T, B, out_r, nullptr, nullptr, train, key_r);
    return;
  }
  fwd_.forward_begin(x, T, B, nullptr, nullptr, train, key);
  rev_.forward_begin(x, T, B, nullptr, nullptr, train, key_r);
  Kernel& k = fwd_.forward_step_kernel();
  const Lstm::StepRange range = fwd_.forward_step_range(2);
  for (int s = 0; s < T; ++s) {
    fwd_.forward_step_args(k, 0, s, out_f);
    rev_.forward_step_args(k, 1, s, out_r);
    k.args_from(2 * Lstm::kForwardStepArgs, out, 2 * H, B, H).launch(range.global, range.local);
  }
  fwd_.forward_end(out_f);
  rev_.forward_end(out_r);
}

void BiLstm::backward(const Buffer<float>* dout, const Buffer<float>* dh_n_fwd,
                      const Buffer<float>* dh_n_rev, Buffer<float>* dx, bool accumulate_dx) {
  const int H = fwd_.hidden_size();
  const SeqView dout_f{dout, 2 * H, 0}, dout_r{dout, 2 * H, H};
  if (!paired_steps || fwd_.steps != rev_.steps || !fwd_.fused_backward() || !rev_.fused_backward()) {
    fwd_.backward(dout_f, dh_n_fwd, nullptr, dx, accumulate_dx);
    rev_.backward(dout_r, dh_n_rev, nullptr, dx, dx != nullptr || accumulate_dx);
    return;
  }
  fwd_.backward_begin(nullptr);
  rev_.backward_begin(nullptr);
  Kernel& k = fwd_.backward_step_kernel();
  const Lstm::StepRange range = fwd_.backward_step_range(2);
  for (int s = fwd_.time_steps() - 1; s >= 0; --s) {
    fwd_.backward_step_args(k, 0, s, dout_f, dh_n_fwd);
    rev_.backward_step_args(k, 1, s, dout_r, dh_n_rev);
    k.args_from(2 * Lstm::kBackwardStepArgs, fwd_.batch(), H).launch(range.global, range.local);
  }
  fwd_.backward_end(dx, accumulate_dx, nullptr, nullptr);
  rev_.backward_end(dx, dx != nullptr || accumulate_dx, nullptr, nullptr);
}

std::vector<Param*> BiLstm::params() {
  std::vector<Param*> all = fwd_.params();
  for (Param* p : rev_.params()) all.push_back(p);
  return all;
}

}  // namespace gesturecl::nn
