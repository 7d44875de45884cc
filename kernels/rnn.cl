// rnn.cl: state helpers shared by the LSTM and GRU programs (prepended to lstm.cl / gru.cl).
//
// State slots. A layer keeps its per-step states in (T+1, B, H) buffers with one slot per time
// step and one for the initial state: the forward direction stores step t in slot t+1 and the
// initial state in slot 0; the reverse direction stores step t in slot t and the initial state
// in slot T. Either way, the states a direction read as "previous" are T consecutive slots, so
// the recurrent weight gradient is one GEMM with K = T*B.

// Initial state slot: hs = h0 (if hs given), hd = h0 * mask (the recurrent-dropout copy the
// recurrent GEMM reads), cs = c0 (LSTM). A missing h0 / c0 means zeros; a missing mask means 1.
__kernel void rnn_init_state(__global float* hs, const int hs_off, __global float* hd,
                             const int hd_off, __global float* cs, const int cs_off,
                             __global const float* h0, __global const float* c0,
                             __global const float* mask, const int n) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float h = h0 ? h0[i] : 0.0f;
  if (hs) hs[hs_off + i] = h;
  hd[hd_off + i] = mask ? h * mask[i] : h;
  if (cs) cs[cs_off + i] = c0 ? c0[i] : 0.0f;
}

// Gradient of the initial hidden state after the backward time loop:
// dh0 = carry + mask * dhrec, where dhrec = dG_first * W_hh is the gradient through the
// recurrent product (taken on the dropped copy of h0) and carry the direct path (GRU's z * h).
__kernel void rnn_state_grad(__global float* dh0, __global const float* carry,
                             __global const float* dhrec, __global const float* mask,
                             const int n) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float rec = mask ? dhrec[i] * mask[i] : dhrec[i];
  dh0[i] = carry ? carry[i] + rec : rec;
}

inline float sigmoidf(const float x) { return 1.0f / (1.0f + exp(-x)); }
