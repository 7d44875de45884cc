#include "nn/layers/lstm.hpp"

namespace gesturecl::nn {

Lstm::Lstm(Context& ctx, const std::string& prefix, int input_size, int hidden_size, bool reverse)
    : Recurrent(ctx, prefix, input_size, hidden_size, 4, reverse),
      forward_pointwise_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_forward_pointwise"),
      backward_pointwise_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_backward_pointwise"),
      gate_blocks_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_gate_blocks"),
      forward_step_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_forward_step"),
      backward_step_(ctx, {"rnn.cl", "lstm.cl"}, "lstm_backward_step"),
      cs_(ctx, 1), hd_(ctx, 1), d_gates_(ctx, 1), dc_carry_(ctx, 1), dhrec_(ctx, 1), c_n_(ctx, 1),
      w_hh_panels_(ctx, static_cast<size_t>(4) * hidden_size * hidden_size) {}

void Lstm::forward(const Buffer<float>& x, int T, int B, SeqView out, const Buffer<float>* h0,
                   const Buffer<float>* c0, bool train, RngKey key) {
  const bool fused = fused_step && hidden_size() % 8 == 0;
  begin_forward(x, T, B, train, key, !fused);
  const int H = H_, BH = B * H, G4 = 4 * H;
  ensure_size(ctx_, cs_, size_t(T + 1) * BH);
  ensure_size(ctx_, hd_, size_t(T + 1) * BH);
  ensure_size(ctx_, c_n_, size_t(BH));
  const Buffer<float>* mask_h = recurrent_mask();
  init_state_.args(nullptr, 0, hd_, initial_slot() * BH, cs_, initial_slot() * BH, h0, c0, mask_h, BH)
      .launch(BH, 64);
  if (fused) {
    gate_blocks_.args(w_hh_t_, weight_hh.value, H).launch(Range(H, G4), Range(std::min(H, 64), 1));
    // One work-item per 8 units x 8 sequences, in work-groups of one: with groups of 4 down the
    // batch (as the GEMM's), the step took 320-430 us instead of 240-300 (B 64, H 256, PoCL,
    // 2 cores; more, smaller tasks balance the two cores better).
    const std::size_t row_groups = (static_cast<std::size_t>(B) + 7) / 8;
    const Range step_items(H / 8, row_groups), step_local(1, 1);
    for (int s = 0; s < T; ++s) {
      const int t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
      forward_step_
          .args(w_hh_t_, proj_, t * B * G4, bias_hh.value, cs_, prev * BH, slot * BH, hd_,
                prev * BH, slot * BH, mask_h, *out.buffer, t * B * out.ld + out.col, out.ld, B, H)
          .launch(step_items, step_local);
    }
  }
  const Range items(H, B), local(std::min(H, 64), 1);
  for (int s = 0; s < T && !fused; ++s) {
    const int t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
    gemm_.run(GemmForm::NN, B, G4, H, 1.0f, {&hd_, prev * BH, H}, {&w_hh_t_, 0, G4}, 1.0f,
              {&proj_, t * B * G4, G4}, &bias_hh.value);
    forward_pointwise_
        .args(proj_, t * B * G4, cs_, prev * BH, slot * BH, hd_, slot * BH, mask_h, *out.buffer,
              t * B * out.ld + out.col, out.ld, B, H)
        .launch(items, local);
  }
  ops_.copy_block(h_n_, 0, H, *out.buffer, last_time() * B * out.ld + out.col, out.ld, B, H);
  ops_.copy_block(c_n_, 0, H, cs_, slot_of(last_time()) * BH, H, B, H);
}

void Lstm::backward(SeqView dout, const Buffer<float>* dh_n, const Buffer<float>* dc_n,
                    Buffer<float>* dx, bool accumulate_dx, Buffer<float>* dh0, Buffer<float>* dc0) {
  const int T = T_, B = B_, H = H_, BH = B * H, G4 = 4 * H;
  if (x_ == nullptr) throw BackendError("Lstm::backward before forward");
  ensure_size(ctx_, d_gates_, size_t(T) * B * G4);
  ensure_size(ctx_, dc_carry_, size_t(BH));
  ensure_size(ctx_, dhrec_, size_t(BH));
  if (dc_n) ops_.copy_block(dc_carry_, 0, H, *dc_n, 0, H, B, H);
  else ops_.fill(dc_carry_, BH, 0.0f);
  const Buffer<float>* mask_h = recurrent_mask();
  if (fused_step && H % 32 == 0) {
    // One launch per step: the product through step t+1's recurrent weights and step t's
    // update (lstm_backward_step); dhrec of the first step only when dh0 is wanted.
    gemm_.pack_panels(w_hh_panels_, {&weight_hh.value, 0, H}, G4, H);  // (4H, 32) panels of W_hh
    const Range items(H / 32, (static_cast<std::size_t>(B) + 7) / 8), local(1, 1);
    for (int s = T - 1; s >= 0; --s) {
      const int t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
      const bool first = s == T - 1;
      const int next_off = first ? 0 : time_of(s + 1) * B * G4;
      backward_step_
          .args(w_hh_panels_, d_gates_, next_off, first ? 0 : 1, t * B * G4, proj_, cs_,
                prev * BH, slot * BH, dout.buffer, t * B * dout.ld + dout.col, dout.ld,
                first ? dh_n : nullptr, dhrec_, mask_h, dc_carry_, B, H)
          .launch(items, local);
    }
    if (dh0) {
      gemm_.run(GemmForm::NN, B, H, G4, 1.0f, {&d_gates_, time_of(0) * B * G4, G4},
                {&weight_hh.value, 0, H}, 0.0f, {&dhrec_, 0, H});
    }
  }
  const Range items(H, B), local(std::min(H, 64), 1);
  for (int s = T - 1; s >= 0 && !(fused_step && H % 32 == 0); --s) {
    const int t = time_of(s), slot = slot_of(t), prev = prev_slot_of(t);
    const bool first = s == T - 1;
    backward_pointwise_
        .args(proj_, t * B * G4, cs_, prev * BH, slot * BH, dout.buffer,
              t * B * dout.ld + dout.col, dout.ld, first ? dh_n : nullptr,
              first ? nullptr : &dhrec_, mask_h, dc_carry_, d_gates_, B, H)
        .launch(items, local);
    gemm_.run(GemmForm::NN, B, H, G4, 1.0f, {&d_gates_, t * B * G4, G4},
              {&weight_hh.value, 0, H}, 0.0f, {&dhrec_, 0, H});
  }
  if (dh0) state_grad_.args(*dh0, nullptr, dhrec_, mask_h, BH).launch(BH, 64);
  if (dc0) ops_.copy_block(*dc0, 0, H, dc_carry_, 0, H, B, H);
  finish_backward(d_gates_, d_gates_, hd_, dx, accumulate_dx);
}

BiLstm::BiLstm(Context& ctx, const std::string& prefix, int input_size, int hidden_size)
    : fwd_(ctx, prefix, input_size, hidden_size, false),
      rev_(ctx, prefix, input_size, hidden_size, true) {}

void BiLstm::forward(const Buffer<float>& x, int T, int B, Buffer<float>& out, bool train,
                     RngKey key) {
  const int H = fwd_.hidden_size();
  fwd_.forward(x, T, B, {&out, 2 * H, 0}, nullptr, nullptr, train, key);
  rev_.forward(x, T, B, {&out, 2 * H, H}, nullptr, nullptr, train,
               RngKey{key.seed, key.step, key.tensor + 2});
}

void BiLstm::backward(const Buffer<float>* dout, const Buffer<float>* dh_n_fwd,
                      const Buffer<float>* dh_n_rev, Buffer<float>* dx, bool accumulate_dx) {
  const int H = fwd_.hidden_size();
  fwd_.backward({dout, 2 * H, 0}, dh_n_fwd, nullptr, dx, accumulate_dx);
  rev_.backward({dout, 2 * H, H}, dh_n_rev, nullptr, dx, dx != nullptr || accumulate_dx);
}

std::vector<Param*> BiLstm::params() {
  std::vector<Param*> all = fwd_.params();
  for (Param* p : rev_.params()) all.push_back(p);
  return all;
}

}  // namespace gesturecl::nn
