// gru.cl: the pointwise parts of the GRU in PyTorch's form (gate order r, z, n; the reset gate
// multiplies the recurrent product: n = tanh(W_in x + b_in + r * (W_hn h + b_hn))), forward and
// backward. One recurrent GEMM per step (linear-before-reset, as cuDNN and oneDNN's lbr_gru):
//   forward, once:   XP = Xd * W_ih^T + b_ih                     (T*B rows, 3H wide)
//   forward, step t: HR_t = Hd_prev * W_hh^T + b_hh;  gru_forward_pointwise
//   backward, step t (reverse order): gru_backward_pointwise; dhrec = dHR_t * W_hh
//                    (gru_backward_step: step t+1's product and step t's update, one launch)
//   backward, once:  dW_ih += dXP^T Xd, dW_hh += dHR^T Hd_prev, db += column sums, dX = dXP W_ih
// Recurrent dropout applies to the copy of h that enters the product (Keras); the carry term
// z * h_{t-1} uses the undropped state.

// Overwrites XP_t with the activated gates [r | z | n], writes h_t to the state slot hs, its
// dropped copy to hd, and to the output.
__kernel void gru_forward_pointwise(__global float* XP, const int xp_off,
                                    __global const float* HR, __global float* hs,
                                    const int h_prev_off, const int h_off, __global float* hd,
                                    __global const float* mask_h, __global float* out,
                                    const int out_off, const int ld_out, const int B,
                                    const int H) {
  const int j = get_global_id(0);
  const int b = get_global_id(1);
  if (j >= H || b >= B) return;
  __global float* x = XP + xp_off + b * 3 * H;
  __global const float* hr = HR + xp_off + b * 3 * H;
  const float r = rnn_sigmoid(x[j] + hr[j]);
  const float z = rnn_sigmoid(x[H + j] + hr[H + j]);
  const float n = rnn_tanh(x[2 * H + j] + r * hr[2 * H + j]);
  x[j] = r;
  x[H + j] = z;
  x[2 * H + j] = n;
  const int bj = b * H + j;
  const float h = (1.0f - z) * n + z * hs[h_prev_off + bj];
  hs[h_off + bj] = h;
  hd[h_off + bj] = mask_h ? h * mask_h[bj] : h;
  out[out_off + b * ld_out + j] = h;
}

// One backward step. The gradient reaching h_t is dH_t (if any) + carry (the direct path
// z_{t+1} * dh_{t+1}, or the final-state gradient at the first step) + mask_h * dhrec. On exit
// carry holds z_t * dh_t. Writes dXP_t = d[r, z, n pre-activations] and
// dHR_t = [dr, dz, d(W_hn h + b_hn)].
__kernel void gru_backward_pointwise(__global const float* XP, const int xp_off,
                                     __global const float* HR, __global const float* hs,
                                     const int h_prev_off, __global const float* dH,
                                     const int dh_off, const int ld_dh,
                                     __global const float* dhrec,
                                     __global const float* mask_h, __global float* carry,
                                     __global float* dXP, __global float* dHR, const int B,
                                     const int H) {
  const int j = get_global_id(0);
  const int b = get_global_id(1);
  if (j >= H || b >= B) return;
  const int bj = b * H + j;
  float dh = carry[bj];
  if (dH) dh += dH[dh_off + b * ld_dh + j];
  if (dhrec) dh += mask_h ? dhrec[bj] * mask_h[bj] : dhrec[bj];

  __global const float* g = XP + xp_off + b * 3 * H;
  const float r = g[j], z = g[H + j], n = g[2 * H + j];
  const float hn = HR[xp_off + b * 3 * H + 2 * H + j];
  const float h_prev = hs[h_prev_off + bj];
  const float d_n = dh * (1.0f - z);
  const float d_z = dh * (h_prev - n);
  carry[bj] = dh * z;
  const float da_n = d_n * (1.0f - n * n);
  const float da_r = da_n * hn * r * (1.0f - r);
  const float da_z = d_z * z * (1.0f - z);

  __global float* dx = dXP + xp_off + b * 3 * H;
  __global float* dr = dHR + xp_off + b * 3 * H;
  dx[j] = da_r;
  dx[H + j] = da_z;
  dx[2 * H + j] = da_n;
  dr[j] = da_r;
  dr[H + j] = da_z;
  dr[2 * H + j] = da_n * r;
}

// ---- The fused forward step (H % 16 == 0): one launch per time step instead of GEMM +
// pointwise.
//
// gru_gate_blocks: W_hh (3H, H) -> Wb, H / 16 panels of (H, 48), one per sixteen hidden units:
// row k of panel p holds W_hh^T[k] for the three gates of units 16p .. 16p+15 (column q * 16 +
// j % 16 is gate q of unit j), contiguous for the work-item of gru_forward_step that owns them
// (as columns of one (H, 3H) transpose, 5-10 % slower a step; T 12,000 at B 1: 224 -> 208 ms).
// Work-item (k, j, q), j / 16 and j % 16 as a shift and a mask, as lstm_gate_blocks.
__kernel void gru_gate_blocks(__global float* Wb, __global const float* W, const int H) {
  const int k = get_global_id(0);  // input unit (column of W)
  const int j = get_global_id(1);  // hidden unit
  const int q = get_global_id(2);  // gate: row q * H + j of W
  if (k >= H || j >= H) return;
  Wb[(j >> 4) * 48 * H + k * 48 + q * 16 + (j & 15)] = W[(q * H + j) * H + k];
}

// One forward step of GRU_STEP_ROWS sequences b0.. (8; the 4-row build serves batches under 8,
// the 1-row build batches under 4) and sixteen hidden units j0..: HR_t = hd_prev (B, H) x panel
// j0/16 of Wb + b_hh, the tile's 48 gate columns (3 float16 accumulators per row in one pass with
// wide vectors; otherwise passes of 4 rows x 16 columns, one per gate, rnn.cl; the one-row build
// in one pass, 6 ymm registers), stored to HR_t (the backward needs it), then the update of
// gru_forward_pointwise on float16 vectors. Rows past B read row B-1 and are not stored; the
// one-row build serves B = 1 (generation), where a 4-row tile computed three rows for nothing.
// Dimension 0 is the group of sequences, 1 the panel, as lstm_forward_step.
#ifndef GRU_STEP_ROWS
#define GRU_STEP_ROWS 8
#endif
#if GESTURECL_WIDE_VECTORS && GRU_STEP_ROWS > 1
// Rows b0 .. b0 + GRU_STEP_ROWS - 1 of A (row stride H; rows past B read row B-1) times the 48
// columns w[k * 48 ..] for k < K, one pass: r[i], z[i], n[i] are the three gates' sixteen units
// of row b0 + i (24 float16 accumulators at 8 rows, in registers as rnn.cl's tiles).
typedef struct {
  float16 r[GRU_STEP_ROWS], z[GRU_STEP_ROWS], n[GRU_STEP_ROWS];
} GruTile;

RNN_INLINE GruTile gru_tile(__global const float* A, const int H, const int b0, const int B,
                        __global const float* w, const int K) {
  __global const float* a[GRU_STEP_ROWS];
  GruTile t;
#pragma unroll
  for (int i = 0; i < GRU_STEP_ROWS; ++i) {
    a[i] = A + min(b0 + i, B - 1) * H;
    t.r[i] = 0.0f;
    t.z[i] = 0.0f;
    t.n[i] = 0.0f;
  }
  for (int k = 0; k < K; ++k) {
    const float16 w0 = vload16(0, w + k * 48);
    const float16 w1 = vload16(0, w + k * 48 + 16);
    const float16 w2 = vload16(0, w + k * 48 + 32);
#pragma unroll
    for (int i = 0; i < GRU_STEP_ROWS; ++i) {
      const float16 x = (float16)(a[i][k]);
      t.r[i] = GESTURECL_FMA(x, w0, t.r[i]);
      t.z[i] = GESTURECL_FMA(x, w1, t.z[i]);
      t.n[i] = GESTURECL_FMA(x, w2, t.n[i]);
    }
  }
  return t;
}
#endif

// gru_forward_pointwise on row b's sixteen units j0.. of a step, from HR_t already stored: the
// gates overwrite XP_t, h_t goes to hs, its dropped copy to hd, and to the output. Every fused
// forward step's update (one row or several).
RNN_INLINE void gru_update16(__global float* XP, const int xp_off, __global const float* HR,
                             __global float* hs, __global float* hd, const int h_prev_off,
                             const int h_off, __global const float* mask_h, __global float* out,
                             const int out_off, const int ld_out, const int b, const int j0, const int H) {
  const int G3 = 3 * H;
  __global float* x = XP + xp_off + b * G3 + j0;
  __global const float* hr = HR + xp_off + b * G3 + j0;
  const float16 r = rnn_sigmoid16(vload16(0, x) + vload16(0, hr));
  const float16 z = rnn_sigmoid16(vload16(0, x + H) + vload16(0, hr + H));
  const float16 n = rnn_tanh16(vload16(0, x + 2 * H) + r * vload16(0, hr + 2 * H));
  vstore16(r, 0, x);
  vstore16(z, 0, x + H);
  vstore16(n, 0, x + 2 * H);
  const int bj = b * H + j0;
  const float16 h = (1.0f - z) * n + z * vload16(0, hs + h_prev_off + bj);
  vstore16(h, 0, hs + h_off + bj);
  vstore16(mask_h ? h * vload16(0, mask_h + bj) : h, 0, hd + h_off + bj);
  vstore16(h, 0, out + out_off + b * ld_out + j0);
}

#if GRU_STEP_ROWS == 1
// The one-row step (both forms): row b's sixteen units j0.. of time step at xp_off, its 48
// gate columns as three float16 accumulators, one pass (6 ymm registers on AVX2), stored to
// HR, then the update. What gru_forward_step and gru_forward_steps both run, so the two give the
// same bits.
RNN_INLINE void gru_row_step(__global const float* Wb, __global float* XP, const int xp_off,
                             __global float* HR, __global const float* bias_hh,
                             __global float* hs, __global float* hd, const int h_prev_off,
                             const int h_off, __global const float* mask_h,
                             __global float* out, const int out_off, const int ld_out,
                             const int b, const int j0, const int H) {
  const int G3 = 3 * H;
  __global const float* a0 = hd + h_prev_off + b * H;
  float16 c0 = 0.0f, c1 = 0.0f, c2 = 0.0f;
  __global const float* w = Wb + (j0 / 16) * 48 * H;
  // Four k a trip (H % 16 == 0), each accumulated in order as one k a trip would: a quarter
  // of the loop's trips, which llvmpipe counts against its loop budget (gru_forward_steps runs
  // this loop (H / 16) x B times a step).
  // Written out, not a loop: llvmpipe counts the trips the compiled code makes.
  for (int k = 0; k < H; k += 4) {
    __global const float* wk = w + k * 48;
    float16 a = (float16)(a0[k]);
    c0 = GESTURECL_FMA(a, vload16(0, wk), c0);
    c1 = GESTURECL_FMA(a, vload16(0, wk + 16), c1);
    c2 = GESTURECL_FMA(a, vload16(0, wk + 32), c2);
    a = (float16)(a0[k + 1]);
    c0 = GESTURECL_FMA(a, vload16(0, wk + 48), c0);
    c1 = GESTURECL_FMA(a, vload16(0, wk + 64), c1);
    c2 = GESTURECL_FMA(a, vload16(0, wk + 80), c2);
    a = (float16)(a0[k + 2]);
    c0 = GESTURECL_FMA(a, vload16(0, wk + 96), c0);
    c1 = GESTURECL_FMA(a, vload16(0, wk + 112), c1);
    c2 = GESTURECL_FMA(a, vload16(0, wk + 128), c2);
    a = (float16)(a0[k + 3]);
    c0 = GESTURECL_FMA(a, vload16(0, wk + 144), c0);
    c1 = GESTURECL_FMA(a, vload16(0, wk + 160), c1);
    c2 = GESTURECL_FMA(a, vload16(0, wk + 176), c2);
  }
  __global float* hr = HR + xp_off + b * G3 + j0;
  vstore16(c0 + vload16(0, bias_hh + j0), 0, hr);
  vstore16(c1 + vload16(0, bias_hh + H + j0), 0, hr + H);
  vstore16(c2 + vload16(0, bias_hh + 2 * H + j0), 0, hr + 2 * H);
  gru_update16(XP, xp_off, HR, hs, hd, h_prev_off, h_off, mask_h, out, out_off, ld_out, b, j0, H);
}

// Several time steps in one launch, for batches under 4 in the CPU shape (generation runs B =
// 1, where a launch a step cost more than the step: 12,000 launches for 10 minutes of speech,
// about 20 us each on PoCL against about 10 us of work). One work-item runs `steps` steps from
// time t0 (backwards for a reverse layer: t0, t0 - 1, ...), each step gru_row_step on every row
// and every sixteen units in turn: the same tiles and so the same bits as gru_forward_step a
// launch a step.
// Why this is correct under OpenCL 1.2's memory model: a step reads hd's and hs's previous slot,
// written in the step before by this same work-item, and OpenCL 1.2 (section 3.3.1) orders a
// work-item's own loads and stores to one global address in program order; there is no other
// work-item. (A work-group with a barrier between steps is correct as well, but on PoCL it ran a
// step in 25-30 us against 10 us for this loop; work-groups cannot be ordered within a launch
// at all in OpenCL 1.2, so a step cannot be spread over the cores without a launch.) The host
// keeps steps x (B x H / 16 x (H / 4 + 1) + B + 1) loop trips within half kWorkItemLoopBudget
// (llvmpipe's limit; its compiled code makes a few per cent more trips than that count): 31 steps
// a launch at H 256, B 1.
__kernel void gru_forward_steps(__global const float* Wb, __global float* XP, __global float* HR,
                                __global const float* bias_hh, __global float* hs, __global float* hd,
                                __global const float* mask_h, __global float* out, const int out_col,
                                const int ld_out, const int B, const int H, const int t0,
                                const int steps, const int reverse) {
  if (get_global_id(0) != 0 || get_global_id(1) != 0) return;
  const int G3 = 3 * H, BH = B * H;
  for (int s = 0; s < steps; ++s) {
    const int t = reverse ? t0 - s : t0 + s;
    const int slot = reverse ? t : t + 1, prev = reverse ? t + 1 : t;
    for (int b = 0; b < B; ++b)
      for (int j0 = 0; j0 < H; j0 += 16)
        gru_row_step(Wb, XP, t * B * G3, HR, bias_hh, hs, hd, prev * BH, slot * BH, mask_h, out,
                     t * B * ld_out + out_col, ld_out, b, j0, H);
  }
}
#endif

__kernel void gru_forward_step(__global const float* Wb, __global float* XP, const int xp_off,
                               __global float* HR, __global const float* bias_hh,
                               __global float* hs, __global float* hd, const int h_prev_off,
                               const int h_off, __global const float* mask_h,
                               __global float* out, const int out_off, const int ld_out,
                               const int B, const int H) {
  const int j0 = get_global_id(1) * 16;
  const int b0 = get_global_id(0) * GRU_STEP_ROWS;
  if (j0 >= H || b0 >= B) return;
#if GRU_STEP_ROWS == 1
  gru_row_step(Wb, XP, xp_off, HR, bias_hh, hs, hd, h_prev_off, h_off, mask_h, out, out_off, ld_out, b0, j0, H);
#else
  const int G3 = 3 * H;
#if GESTURECL_WIDE_VECTORS
  // 4 or 8 rows in one pass (GruTile below): gate q (r, z, n) of row r, sixteen units each.
  const GruTile t = gru_tile(hd + h_prev_off, H, b0, B, Wb + (j0 / 16) * 48 * H, H);
  const float16 br = vload16(0, bias_hh + j0), bz = vload16(0, bias_hh + H + j0);
  const float16 bn = vload16(0, bias_hh + 2 * H + j0);
#pragma unroll
  for (int r = 0; r < GRU_STEP_ROWS; ++r) {
    if (b0 + r < B) {
      __global float* hr = HR + xp_off + (b0 + r) * G3 + j0;
      vstore16(t.r[r] + br, 0, hr);
      vstore16(t.z[r] + bz, 0, hr + H);
      vstore16(t.n[r] + bn, 0, hr + 2 * H);
    }
  }
#else
  // Passes of 4 rows x 16 columns (rnn.cl), one per gate q (r, z, n) and group of 4 rows.
  for (int rb = b0; rb < min(b0 + GRU_STEP_ROWS, B); rb += 4) {
    for (int q = 0; q < 3; ++q) {
      const RnnPass4x16 p = rnn_pass_4x16(hd + h_prev_off, H, rb, B, Wb + (j0 / 16) * 48 * H + q * 16, 48, H);
      const float16 bq = vload16(0, bias_hh + q * H + j0);
#pragma unroll
      for (int r = 0; r < 4; ++r) {
        if (rb + r < B) vstore16(p.q[r] + bq, 0, HR + xp_off + (rb + r) * G3 + q * H + j0);
      }
    }
  }
#endif
  for (int b = b0; b < min(b0 + GRU_STEP_ROWS, B); ++b) {
    gru_update16(XP, xp_off, HR, hs, hd, h_prev_off, h_off, mask_h, out, out_off, ld_out, b, j0, H);
  }
#endif
}

// ---- The fused backward step (H % 32 == 0): one launch per time step instead of
// gru_backward_pointwise + the per-step GEMM, as lstm_backward_step.
//
// One backward step of eight sequences b0.. and 32 hidden units j0..: first dhrec = dHR_next
// (B, 3H) x W_hh (3H, H) for the tile, the gradient through the next step's recurrent product
// (the unfused loop's GEMM after gru_backward_pointwise of step t+1; skipped when has_next == 0,
// the last time step), stored to dhrec; then gru_backward_pointwise's update of the tile,
// sixteen units at a time. dHR_next and dHR_t are different time slices of dHR. Wp is W_hh as
// H / 32 column panels of (3H, 32) (nn::Gemm::pack_panels), so the work-item streams its 32
// units' block contiguously.
__kernel void gru_backward_step(__global const float* Wp, __global float* dHR, const int next_off,
                                const int has_next, const int xp_off,
                                __global const float* XP, __global const float* HR,
                                __global const float* hs, const int h_prev_off,
                                __global const float* dH, const int dh_off, const int ld_dh,
                                __global float* dhrec, __global const float* mask_h,
                                __global float* carry, __global float* dXP, const int B,
                                const int H) {
  const int j0 = get_global_id(1) * 32;
  const int b0 = get_global_id(0) * 8;
  if (j0 >= H || b0 >= B) return;
  const int G3 = 3 * H;
  if (has_next) {
    rnn_tile_8x32_into(dhrec, H, j0, dHR + next_off, G3, b0, B, Wp + (j0 / 32) * 32 * G3, 32, G3);
  }
  for (int b = b0; b < min(b0 + 8, B); ++b) {
    for (int u = j0; u < j0 + 32; u += 16) {
      const int bj = b * H + u;
      float16 dh = vload16(0, carry + bj);
      if (dH) dh += vload16(0, dH + dh_off + b * ld_dh + u);
      if (has_next) dh += mask_h ? vload16(0, dhrec + bj) * vload16(0, mask_h + bj) : vload16(0, dhrec + bj);
      __global const float* g = XP + xp_off + b * G3 + u;
      const float16 r = vload16(0, g), z = vload16(0, g + H), n = vload16(0, g + 2 * H);
      const float16 hn = vload16(0, HR + xp_off + b * G3 + 2 * H + u);
      const float16 h_prev = vload16(0, hs + h_prev_off + bj);
      vstore16(dh * z, 0, carry + bj);
      const float16 da_n = dh * (1.0f - z) * (1.0f - n * n);
      const float16 da_r = da_n * hn * r * (1.0f - r);
      const float16 da_z = dh * (h_prev - n) * z * (1.0f - z);
      __global float* dx = dXP + xp_off + b * G3 + u;
      __global float* dr = dHR + xp_off + b * G3 + u;
      vstore16(da_r, 0, dx);
      vstore16(da_z, 0, dx + H);
      vstore16(da_n, 0, dx + 2 * H);
      vstore16(da_r, 0, dr);
      vstore16(da_z, 0, dr + H);
      vstore16(da_n * r, 0, dr + 2 * H);
    }
  }
}

// ---- The SIMT shape of the two fused steps (rnn.cl's RNN_SIMT_*): a work-item per hidden unit
// j (global id 0) of up to RNN_SIMT_FWD_RPI or _BWD_RPI sequences, in work-groups of units x rows, the same
// arguments as gru_forward_step and gru_backward_step but the weights as the lanes read them:
// Wt = W_hh^T (H, 3H) for the forward (a lane's gate columns j, H + j, 2H + j), Whh = W_hh
// (3H, H) for the backward's dhrec = dHR_next W_hh.
#if RNN_SIMT_LOCAL
#define GRU_SIMT_SLICES(RPI, Q)                                                                        \
  __local float As[RNN_SIMT_ROWS * RPI * RNN_SIMT_TK], Ws[RNN_SIMT_TK * Q * RNN_SIMT_UNITS]
#else
#define GRU_SIMT_SLICES(RPI, Q) __local float As[1], Ws[1]  /* not staged: unused */
#endif

// gru_forward_step's step for lane j's sequences: HR_t = hd_prev W_hh^T + b_hh for the three
// gates (stored: the backward reads them), then the update of gru_forward_pointwise.
__kernel void gru_forward_step_simt(__global const float* Wt, __global float* XP, const int xp_off,
                                    __global float* HR, __global const float* bias_hh,
                                    __global float* hs, __global float* hd, const int h_prev_off,
                                    const int h_off, __global const float* mask_h,
                                    __global float* out, const int out_off, const int ld_out,
                                    const int B, const int H) {
  GRU_SIMT_SLICES(RNN_SIMT_FWD_RPI, 3);
  float acc[RNN_SIMT_FWD_RPI][3];
  rnn_simt_product_gru_forward(acc, hd + h_prev_off, H, B, Wt, 3 * H, H, H, H, As, Ws);
  const int j = get_global_id(0);
  if (j >= H) return;
  const int G3 = 3 * H, R = rnn_simt_rpi(B, RNN_SIMT_FWD_RPI), b0 = rnn_simt_row0(R);
  const float br = bias_hh[j], bz = bias_hh[H + j], bn = bias_hh[2 * H + j];
#pragma unroll
  for (int i = 0; i < RNN_SIMT_FWD_RPI; ++i) {
    const int b = b0 + i * (int)get_local_size(1);
    if (i >= R || b >= B) continue;
    __global float* hr = HR + xp_off + b * G3 + j;
    const float hr_r = acc[i][0] + br, hr_z = acc[i][1] + bz, hr_n = acc[i][2] + bn;
    hr[0] = hr_r;
    hr[H] = hr_z;
    hr[2 * H] = hr_n;
    __global float* x = XP + xp_off + b * G3 + j;
    const float r = rnn_sigmoid(x[0] + hr_r);
    const float z = rnn_sigmoid(x[H] + hr_z);
    const float n = rnn_tanh(x[2 * H] + r * hr_n);
    x[0] = r;
    x[H] = z;
    x[2 * H] = n;
    const int bj = b * H + j;
    const float h = (1.0f - z) * n + z * hs[h_prev_off + bj];
    hs[h_off + bj] = h;
    hd[h_off + bj] = mask_h ? h * mask_h[bj] : h;
    out[out_off + b * ld_out + j] = h;
  }
}

// gru_backward_step's step for lane j's sequences: dhrec = dHR_next (B, 3H) x W_hh (3H, H) at
// (b, j) (when has_next), kept in registers (dhrec is not written), then gru_backward_pointwise's
// update.
__kernel void gru_backward_step_simt(__global const float* Whh, __global float* dHR, const int next_off,
                                     const int has_next, const int xp_off,
                                     __global const float* XP, __global const float* HR,
                                     __global const float* hs, const int h_prev_off,
                                     __global const float* dH, const int dh_off, const int ld_dh,
                                     __global float* dhrec, __global const float* mask_h,
                                     __global float* carry, __global float* dXP, const int B,
                                     const int H) {
  GRU_SIMT_SLICES(RNN_SIMT_BWD_RPI, 1);
  (void)dhrec;
  const int G3 = 3 * H;
  float rec[RNN_SIMT_BWD_RPI][1];
  if (has_next) rnn_simt_product_backward(rec, dHR + next_off, G3, B, Whh, H, 0, G3, H, As, Ws);
  const int j = get_global_id(0);
  if (j >= H) return;
  const int R = rnn_simt_rpi(B, RNN_SIMT_BWD_RPI), b0 = rnn_simt_row0(R);
#pragma unroll
  for (int i = 0; i < RNN_SIMT_BWD_RPI; ++i) {
    const int b = b0 + i * (int)get_local_size(1);
    if (i >= R || b >= B) continue;
    const int bj = b * H + j;
    float dh = carry[bj];
    if (dH) dh += dH[dh_off + b * ld_dh + j];
    if (has_next) dh += mask_h ? rec[i][0] * mask_h[bj] : rec[i][0];
    __global const float* g = XP + xp_off + b * G3 + j;
    const float r = g[0], z = g[H], n = g[2 * H];
    const float hn = HR[xp_off + b * G3 + 2 * H + j];
    const float h_prev = hs[h_prev_off + bj];
    carry[bj] = dh * z;
    const float da_n = dh * (1.0f - z) * (1.0f - n * n);
    const float da_r = da_n * hn * r * (1.0f - r);
    const float da_z = dh * (h_prev - n) * z * (1.0f - z);
    __global float* dx = dXP + xp_off + b * G3 + j;
    __global float* dr = dHR + xp_off + b * G3 + j;
    dx[0] = da_r;
    dx[H] = da_z;
    dx[2 * H] = da_n;
    dr[0] = da_r;
    dr[H] = da_z;
    dr[2 * H] = da_n * r;
  }
}
#undef GRU_SIMT_SLICES
