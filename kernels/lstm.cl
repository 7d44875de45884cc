// lstm.cl: the pointwise parts of the LSTM (PyTorch's form and gate order i, f, g, o), forward
// and backward. The products are GEMMs (gemm.cl) the host enqueues around these kernels:
//   forward, once:   G = Xd * W_ih^T + b_ih            (T*B rows)
//   forward, step t: G_t += Hd_prev * W_hh^T + b_hh;  lstm_forward_pointwise
//   backward, step t (reverse order): lstm_backward_pointwise; dhrec = dG_t * W_hh
//   backward, once:  dW_ih += dG^T Xd, dW_hh += dG^T Hd_prev, db += column sums, dX = dG W_ih
// Work-item (j, b): hidden unit j (dimension 0, so PoCL vectorises across units), sequence b.
// A gate row of G is [i | f | g | o], each H wide.

// Activates the gate slice G_t in place (i, f, o sigmoid; g tanh), updates the cell state,
// and writes h_t to the output (row stride ld_out, column offset already in out_off) and
// h_t * mask_h to the recurrent-dropout copy hd.
__kernel void lstm_forward_pointwise(__global float* G, const int g_off, __global float* cs,
                                     const int c_prev_off, const int c_off, __global float* hd,
                                     const int hd_off, __global const float* mask_h,
                                     __global float* out, const int out_off, const int ld_out,
                                     const int B, const int H) {
  const int j = get_global_id(0);
  const int b = get_global_id(1);
  if (j >= H || b >= B) return;
  __global float* g = G + g_off + b * 4 * H;
  const float i_g = rnn_sigmoid(g[j]);
  const float f_g = rnn_sigmoid(g[H + j]);
  const float g_g = rnn_tanh(g[2 * H + j]);
  const float o_g = rnn_sigmoid(g[3 * H + j]);
  g[j] = i_g;
  g[H + j] = f_g;
  g[2 * H + j] = g_g;
  g[3 * H + j] = o_g;
  const int bj = b * H + j;
  const float c = f_g * cs[c_prev_off + bj] + i_g * g_g;
  cs[c_off + bj] = c;
  const float h = o_g * rnn_tanh(c);
  out[out_off + b * ld_out + j] = h;
  hd[hd_off + bj] = mask_h ? h * mask_h[bj] : h;
}

// One backward step. The gradient reaching h_t is dH_t (the output gradient, if any) + dh_extra
// (the final-state gradient, first step only) + mask_h * dhrec (through the next step's
// recurrent product; absent at the first step). dc_carry holds dc_{t} on entry and dc_{t-1}
// on exit. Writes the pre-activation gate gradients dG_t.
__kernel void lstm_backward_pointwise(__global const float* G, const int g_off,
                                      __global const float* cs, const int c_prev_off,
                                      const int c_off, __global const float* dH,
                                      const int dh_off, const int ld_dh,
                                      __global const float* dh_extra,
                                      __global const float* dhrec,
                                      __global const float* mask_h, __global float* dc_carry,
                                      __global float* dG, const int B, const int H) {
  const int j = get_global_id(0);
  const int b = get_global_id(1);
  if (j >= H || b >= B) return;
  const int bj = b * H + j;
  float dh = dH ? dH[dh_off + b * ld_dh + j] : 0.0f;
  if (dh_extra) dh += dh_extra[bj];
  if (dhrec) dh += mask_h ? dhrec[bj] * mask_h[bj] : dhrec[bj];

  __global const float* g = G + g_off + b * 4 * H;
  const float i_g = g[j], f_g = g[H + j], g_g = g[2 * H + j], o_g = g[3 * H + j];
  const float tc = rnn_tanh(cs[c_off + bj]);
  const float dc = dc_carry[bj] + dh * o_g * (1.0f - tc * tc);
  const float d_o = dh * tc;
  const float d_i = dc * g_g;
  const float d_f = dc * cs[c_prev_off + bj];
  const float d_g = dc * i_g;
  dc_carry[bj] = dc * f_g;

  __global float* dg = dG + g_off + b * 4 * H;
  dg[j] = d_i * i_g * (1.0f - i_g);
  dg[H + j] = d_f * f_g * (1.0f - f_g);
  dg[2 * H + j] = d_g * (1.0f - g_g * g_g);
  dg[3 * H + j] = d_o * o_g * (1.0f - o_g);
}

// ---- The fused step (H % 8 == 0): one launch per time step instead of GEMM + pointwise.
//
// lstm_gate_blocks: W_hh (4H, H) -> Wb, H / 8 panels of (H, 32), one per eight hidden units:
// row k of panel p holds W_hh^T[k] for the four gates of units 8p .. 8p+7 (column q * 8 + j % 8
// is gate q of unit j), which is what one work-item of lstm_forward_step needs, contiguous: the
// same values as columns of one (H, 4H) transpose, read 4H floats apart, took 10-20 % longer a
// step (B 32 and 64, H 256; minima of eight alternating runs 115 -> 102 and 222 -> 198 us).
// Work-item (k, j, q): a range without divisions by H, and j / 8, j % 8 as a shift and a mask
// (oclgrind's uninitialised-value check stops at the `freeze` LLVM makes of a paired / and %,
// as in gemm_pack_panels).
__kernel void lstm_gate_blocks(__global float* Wb, __global const float* W, const int H) {
  const int k = get_global_id(0);  // input unit (column of W)
  const int j = get_global_id(1);  // hidden unit
  const int q = get_global_id(2);  // gate: row q * H + j of W
  if (k >= H || j >= H) return;
  Wb[(j >> 3) * 32 * H + k * 32 + q * 8 + (j & 7)] = W[(q * H + j) * H + k];
}

// One forward step of eight sequences b0.. and eight hidden units j0..: the recurrent product
// hd_prev (B, H) x panel jb of Wb (H, 32), the tile's 32 gate columns (an 8 x 32 register tile in
// one pass with wide vectors, or in four passes of 4 x 16, rnn.cl), then the update of
// lstm_forward_pointwise on float8 vectors. G_t holds the input projection (with
// b_ih) on entry and the activated gates on exit; b_hh is added here. hd holds both the
// previous slot (read) and this step's (written). Rows past B read row B-1 and are not stored.
// Two directions' arguments (a BiLSTM's forward and reverse steps of the same index, one
// launch for both: dimension 2 picks the set, once, as an LstmForwardDir); a single LSTM
// launches dimension 2 of size 1. Dimension 0 is the group of 8 sequences, 1 the panel
// (Lstm::step_items says why).
typedef struct {
  __global const float* Wb;  // the gate blocks; W_hh^T (H, 4H) in lstm_forward_step_simt
  __global float* G;
  int g_off;
  __global const float* bias_hh;
  __global float* cs;
  int c_prev_off, c_off;
  __global float* hd;
  int hd_prev_off, hd_off;
  __global const float* mask_h;
  int out_off;
} LstmForwardDir;

// The update of lstm_forward_pointwise for row b's eight units j0.., from its activated gates:
// the gates into G_t (g: that row's gates), the cell, the output and the recurrent-dropout copy.
RNN_INLINE void lstm_forward_update(const LstmForwardDir d, __global float* g, __global float* out, const int ld_out,
                                    const int H, const int b, const int j0, const float8 i_g, const float8 f_g,
                                    const float8 g_g, const float8 o_g) {
  vstore8(i_g, 0, g);
  vstore8(f_g, 0, g + H);
  vstore8(g_g, 0, g + 2 * H);
  vstore8(o_g, 0, g + 3 * H);
  const int bj = b * H + j0;
  const float8 c = f_g * vload8(0, d.cs + d.c_prev_off + bj) + i_g * g_g;
  vstore8(c, 0, d.cs + d.c_off + bj);
  const float8 h = o_g * rnn_tanh8(c);
  vstore8(h, 0, out + d.out_off + b * ld_out + j0);
  vstore8(d.mask_h ? h * vload8(0, d.mask_h + bj) : h, 0, d.hd + d.hd_off + bj);
}

RNN_INLINE void lstm_forward_tile(const LstmForwardDir d, __global float* out, const int ld_out, const int B,
                              const int H, const int b0, const int jb) {
  const int G4 = 4 * H, j0 = jb * 8;
  for (int b = b0; b < min(b0 + 8, B); ++b) {  // the tile's input projection (RNN_PREFETCH)
    __global const float* g = d.G + d.g_off + b * G4 + j0;
    RNN_PREFETCH(g);
    RNN_PREFETCH(g + H);
    RNN_PREFETCH(g + 2 * H);
    RNN_PREFETCH(g + 3 * H);
  }
#if GESTURECL_WIDE_VECTORS
  // lo[r]: gates i | f of row r (16 lanes: 8 units each); hi[r]: gates g | o.
  const RnnTile8x32 t = rnn_tile_8x32(d.hd + d.hd_prev_off, H, b0, B, d.Wb + jb * 32 * H, 32, H);
  const float8 bi = vload8(0, d.bias_hh + j0), bf = vload8(0, d.bias_hh + H + j0);
  const float8 bg = vload8(0, d.bias_hh + 2 * H + j0), bo = vload8(0, d.bias_hh + 3 * H + j0);
  // Pre-activations into G_t first (the accumulators die here), then the update of
  // lstm_forward_pointwise from G_t, sixteen lanes (two gates) an operation.
#pragma unroll
  for (int r = 0; r < 8; ++r) {
    if (b0 + r < B) {
      __global float* g = d.G + d.g_off + (b0 + r) * G4 + j0;
      vstore8(t.lo[r].lo + vload8(0, g) + bi, 0, g);
      vstore8(t.lo[r].hi + vload8(0, g + H) + bf, 0, g + H);
      vstore8(t.hi[r].lo + vload8(0, g + 2 * H) + bg, 0, g + 2 * H);
      vstore8(t.hi[r].hi + vload8(0, g + 3 * H) + bo, 0, g + 3 * H);
    }
  }
  // tanh(x) = 2 sigmoid(2x) - 1, rnn_tanh's own form (the same bits): with the g lanes of g | o
  // doubled, one sigmoid16 activates both gates. Eight lanes at a time, as the passes below, the
  // activations were about 30 % of the step (B 32, H 256, AVX-512 EPYC; performance log,
  // 2026-12-25). The loop over rows stays rolled: unrolled, its activations spilled registers.
  const float16 two_one = (float16)((float8)2.0f, (float8)1.0f);
  for (int b = b0; b < min(b0 + 8, B); ++b) {
    __global float* g = d.G + d.g_off + b * G4 + j0;
    const float16 s_if = rnn_sigmoid16((float16)(vload8(0, g), vload8(0, g + H)));
    const float16 x_go = (float16)(vload8(0, g + 2 * H), vload8(0, g + 3 * H)) * two_one;
    const float16 s_go = rnn_sigmoid16(x_go);
    lstm_forward_update(d, g, out, ld_out, H, b, j0, s_if.lo, s_if.hi, 2.0f * s_go.lo - 1.0f, s_go.hi);
  }
#else
  // The product in passes of 4 rows x 16 columns (rnn.cl): columns 0-15 of the panel are
  // gates i | f of the eight units, 16-31 gates g | o. Each pass adds its pre-activations and
  // b_hh into G_t; the update below reads them back.
  for (int rb = b0; rb < min(b0 + 8, B); rb += 4) {
    for (int h = 0; h < 2; ++h) {
      const RnnPass4x16 p = rnn_pass_4x16(d.hd + d.hd_prev_off, H, rb, B, d.Wb + jb * 32 * H + h * 16, 32, H);
      const int q = 2 * h * H;  // first gate of this half: i (h 0) or g (h 1)
      const float8 b_lo = vload8(0, d.bias_hh + q + j0), b_hi = vload8(0, d.bias_hh + q + H + j0);
#pragma unroll
      for (int r = 0; r < 4; ++r) {
        if (rb + r < B) {
          __global float* g = d.G + d.g_off + (rb + r) * G4 + q + j0;
          vstore8(p.q[r].lo + vload8(0, g) + b_lo, 0, g);
          vstore8(p.q[r].hi + vload8(0, g + H) + b_hi, 0, g + H);
        }
      }
    }
  }
  for (int b = b0; b < min(b0 + 8, B); ++b) {
    __global float* g = d.G + d.g_off + b * G4 + j0;
    const float8 i_g = rnn_sigmoid8(vload8(0, g));
    const float8 f_g = rnn_sigmoid8(vload8(0, g + H));
    const float8 g_g = rnn_tanh8(vload8(0, g + 2 * H));
    const float8 o_g = rnn_sigmoid8(vload8(0, g + 3 * H));
    lstm_forward_update(d, g, out, ld_out, H, b, j0, i_g, f_g, g_g, o_g);
  }
#endif
}

// The kernel's parameters: each direction's in LstmForwardDir's order (set n), then the shared.
#define LSTM_FORWARD_DIR(W, n)                                                                    \
  __global const float *W##n, __global float *G##n, const int g_off##n,                          \
      __global const float *bias_hh##n, __global float *cs##n, const int c_prev_off##n,           \
      const int c_off##n, __global float *hd##n, const int hd_prev_off##n, const int hd_off##n,   \
      __global const float *mask_h##n, const int out_off##n
__kernel void lstm_forward_step(LSTM_FORWARD_DIR(Wb, 0), LSTM_FORWARD_DIR(Wb, 1), __global float* out,
                                const int ld_out, const int B, const int H) {
  const int jb = get_global_id(1);
  const int b0 = get_global_id(0) * 8;
  if (jb * 8 >= H || b0 >= B) return;
  const LstmForwardDir d0 = {Wb0, G0, g_off0, bias_hh0, cs0, c_prev_off0, c_off0, hd0, hd_prev_off0, hd_off0, mask_h0, out_off0};
  const LstmForwardDir d1 = {Wb1, G1, g_off1, bias_hh1, cs1, c_prev_off1, c_off1, hd1, hd_prev_off1, hd_off1, mask_h1, out_off1};
  lstm_forward_tile(get_global_id(2) ? d1 : d0, out, ld_out, B, H, b0, jb);
}

// One backward step of eight sequences b0.. and 32 hidden units j0.. (H % 32 == 0): first
// dhrec = dG_next (B, 4H) x W_hh (4H, H) for the tile (the gradient through the next step's
// recurrent product, as the GEMM of the unfused loop; skipped when has_next == 0, the last
// time step), stored to dhrec; then lstm_backward_pointwise's update of the tile, sixteen units
// at a time. dG_next and dG_t are different time slices of the gate-gradient buffer. Wp is
// W_hh as H / 32 column panels of (4H, 32) (gemm_pack_panels, via nn::Gemm::pack_panels), so
// the work-item streams its 32 units' block contiguously instead of reading 32 floats from
// each of 4H rows H floats apart (that took 7-15 % longer a step: medians of ten alternating
// runs at H 256, 133 -> 114 us at B 32, 239 -> 216 at B 64).
// Two directions' arguments (picked once, as an LstmBackwardDir) and the work-items' order, as
// lstm_forward_step.
typedef struct {
  __global const float* Wp;  // the column panels; W_hh (4H, H) in lstm_backward_step_simt
  __global float* dG;
  int next_off, has_next, g_off;
  __global const float* Gact;
  __global const float* cs;
  int c_prev_off, c_off;
  __global const float* dH;
  int dh_off, ld_dh;
  __global const float* dh_extra;
  __global float* dhrec;
  __global const float* mask_h;
  __global float* dc_carry;
} LstmBackwardDir;

RNN_INLINE void lstm_backward_tile(const LstmBackwardDir d, const int B, const int H, const int b0, const int j0) {
  const int G4 = 4 * H;
  for (int b = b0; b < min(b0 + 8, B); ++b) {  // the update's gates, cells and dH (RNN_PREFETCH)
    for (int u = j0; u < j0 + 32; u += 16) {
      __global const float* g = d.Gact + d.g_off + b * G4 + u;
      RNN_PREFETCH(g);
      RNN_PREFETCH(g + H);
      RNN_PREFETCH(g + 2 * H);
      RNN_PREFETCH(g + 3 * H);
      RNN_PREFETCH(d.cs + d.c_off + b * H + u);
      RNN_PREFETCH(d.cs + d.c_prev_off + b * H + u);
      if (d.dH) RNN_PREFETCH(d.dH + d.dh_off + b * d.ld_dh + u);
    }
  }
  if (d.has_next) {
    rnn_tile_8x32_into(d.dhrec, H, j0, d.dG + d.next_off, G4, b0, B, d.Wp + (j0 / 32) * 32 * G4, 32, G4);
  }
  for (int b = b0; b < min(b0 + 8, B); ++b) {
    for (int u = j0; u < j0 + 32; u += 16) {
      const int bj = b * H + u;
      float16 dh = d.dH ? vload16(0, d.dH + d.dh_off + b * d.ld_dh + u) : (float16)0.0f;
      if (d.dh_extra) dh += vload16(0, d.dh_extra + bj);
      if (d.has_next) dh += d.mask_h ? vload16(0, d.dhrec + bj) * vload16(0, d.mask_h + bj) : vload16(0, d.dhrec + bj);
      __global const float* g = d.Gact + d.g_off + b * G4 + u;
      const float16 i_g = vload16(0, g), f_g = vload16(0, g + H);
      const float16 g_g = vload16(0, g + 2 * H), o_g = vload16(0, g + 3 * H);
      const float16 tc = rnn_tanh16(vload16(0, d.cs + d.c_off + bj));
      const float16 dc = vload16(0, d.dc_carry + bj) + dh * o_g * (1.0f - tc * tc);
      vstore16(dc * f_g, 0, d.dc_carry + bj);
      __global float* dg = d.dG + d.g_off + b * G4 + u;
      vstore16(dc * g_g * i_g * (1.0f - i_g), 0, dg);
      vstore16(dc * vload16(0, d.cs + d.c_prev_off + bj) * f_g * (1.0f - f_g), 0, dg + H);
      vstore16(dc * i_g * (1.0f - g_g * g_g), 0, dg + 2 * H);
      vstore16(dh * tc * o_g * (1.0f - o_g), 0, dg + 3 * H);
    }
  }
}

// The kernel's parameters: each direction's in LstmBackwardDir's order (set n), then the shared.
#define LSTM_BACKWARD_DIR(W, n)                                                                  \
  __global const float *W##n, __global float *dG##n, const int next_off##n,                     \
      const int has_next##n, const int g_off##n, __global const float *Gact##n,                  \
      __global const float *cs##n, const int c_prev_off##n, const int c_off##n,                  \
      __global const float *dH##n, const int dh_off##n, const int ld_dh##n,                      \
      __global const float *dh_extra##n, __global float *dhrec##n,                               \
      __global const float *mask_h##n, __global float *dc_carry##n
__kernel void lstm_backward_step(LSTM_BACKWARD_DIR(Wp, 0), LSTM_BACKWARD_DIR(Wp, 1), const int B,
                                 const int H) {
  const int j0 = get_global_id(1) * 32;
  const int b0 = get_global_id(0) * 8;
  if (j0 >= H || b0 >= B) return;
  const LstmBackwardDir d0 = {Wp0, dG0, next_off0, has_next0, g_off0, Gact0, cs0, c_prev_off0, c_off0,
                              dH0, dh_off0, ld_dh0, dh_extra0, dhrec0, mask_h0, dc_carry0};
  const LstmBackwardDir d1 = {Wp1, dG1, next_off1, has_next1, g_off1, Gact1, cs1, c_prev_off1, c_off1,
                              dH1, dh_off1, ld_dh1, dh_extra1, dhrec1, mask_h1, dc_carry1};
  lstm_backward_tile(get_global_id(2) ? d1 : d0, B, H, b0, j0);
}

// ---- The SIMT shape of the two fused steps (rnn.cl's RNN_SIMT_*): a work-item per hidden unit
// j (global id 0) of up to RNN_SIMT_FWD_RPI or _BWD_RPI sequences (rnn_simt_rpi, rnn_simt_row0), in work-groups
// of units x rows; dimension 2 picks the direction's argument set, as above. The same arguments
// in the same order, but the weights as the lanes read them best: Wt = W_hh^T (H, 4H) for the
// forward (a lane's four gate columns j, H + j, 2H + j, 3H + j; neighbouring lanes, neighbouring
// columns), Whh = W_hh (4H, H) itself for the backward's dhrec = dG_next W_hh. The gate blocks
// and column panels of the CPU shape would put neighbouring units 32 floats or a panel apart.
#if RNN_SIMT_LOCAL
#define LSTM_SIMT_SLICES(RPI, Q)                                                                       \
  __local float As[RNN_SIMT_ROWS * RPI * RNN_SIMT_TK], Ws[RNN_SIMT_TK * Q * RNN_SIMT_UNITS]
#else
#define LSTM_SIMT_SLICES(RPI, Q) __local float As[1], Ws[1]  /* not staged: unused */
#endif

// lstm_forward_step's step for lane j's sequences: the four gates' recurrent product, then the
// update of lstm_forward_pointwise.
RNN_INLINE void lstm_forward_simt(const LstmForwardDir d, __global float* out, const int ld_out, const int B,
                                  const int H, __local float* As, __local float* Ws) {
  float acc[RNN_SIMT_FWD_RPI][4];
  rnn_simt_product_lstm_forward(acc, d.hd + d.hd_prev_off, H, B, d.Wb, 4 * H, H, H, H, As, Ws);
  const int j = get_global_id(0);
  if (j >= H) return;
  const int R = rnn_simt_rpi(B, RNN_SIMT_FWD_RPI), b0 = rnn_simt_row0(R);
  const float bi = d.bias_hh[j], bf = d.bias_hh[H + j], bg = d.bias_hh[2 * H + j], bo = d.bias_hh[3 * H + j];
#pragma unroll
  for (int i = 0; i < RNN_SIMT_FWD_RPI; ++i) {
    const int b = b0 + i * (int)get_local_size(1);
    if (i >= R || b >= B) continue;
    __global float* g = d.G + d.g_off + b * 4 * H + j;
    const float i_g = rnn_sigmoid(acc[i][0] + g[0] + bi);
    const float f_g = rnn_sigmoid(acc[i][1] + g[H] + bf);
    const float g_g = rnn_tanh(acc[i][2] + g[2 * H] + bg);
    const float o_g = rnn_sigmoid(acc[i][3] + g[3 * H] + bo);
    g[0] = i_g;
    g[H] = f_g;
    g[2 * H] = g_g;
    g[3 * H] = o_g;
    const int bj = b * H + j;
    const float c = f_g * d.cs[d.c_prev_off + bj] + i_g * g_g;
    d.cs[d.c_off + bj] = c;
    const float h = o_g * rnn_tanh(c);
    out[d.out_off + b * ld_out + j] = h;
    d.hd[d.hd_off + bj] = d.mask_h ? h * d.mask_h[bj] : h;
  }
}

// The direction's set is picked by a branch, not a select of the two sets' pointers: each
// branch reads its own arguments, the same for every lane (dimension 2's work-groups are one
// deep, so the branch is uniform, barriers included), for a compiler that would otherwise load
// every operand through per-lane selected pointers (llvmpipe measured the same either way).
__kernel void lstm_forward_step_simt(LSTM_FORWARD_DIR(Wt, 0), LSTM_FORWARD_DIR(Wt, 1), __global float* out,
                                     const int ld_out, const int B, const int H) {
  LSTM_SIMT_SLICES(RNN_SIMT_FWD_RPI, 4);
  if (get_global_id(2) == 0) {
    const LstmForwardDir d0 = {Wt0, G0, g_off0, bias_hh0, cs0, c_prev_off0, c_off0, hd0, hd_prev_off0, hd_off0, mask_h0, out_off0};
    lstm_forward_simt(d0, out, ld_out, B, H, As, Ws);
  } else {
    const LstmForwardDir d1 = {Wt1, G1, g_off1, bias_hh1, cs1, c_prev_off1, c_off1, hd1, hd_prev_off1, hd_off1, mask_h1, out_off1};
    lstm_forward_simt(d1, out, ld_out, B, H, As, Ws);
  }
}

// lstm_backward_step's step for lane j's sequences: dhrec = dG_next (B, 4H) x W_hh (4H, H) at
// (b, j) (when has_next), kept in registers (the CPU shape's dhrec buffer is not written), then
// the update of lstm_backward_pointwise.
RNN_INLINE void lstm_backward_simt(const LstmBackwardDir d, const int B, const int H, __local float* As,
                                   __local float* Ws) {
  const int G4 = 4 * H;
  float rec[RNN_SIMT_BWD_RPI][1];
  if (d.has_next) rnn_simt_product_backward(rec, d.dG + d.next_off, G4, B, d.Wp, H, 0, G4, H, As, Ws);
  const int j = get_global_id(0);
  if (j >= H) return;
  const int R = rnn_simt_rpi(B, RNN_SIMT_BWD_RPI), b0 = rnn_simt_row0(R);
#pragma unroll
  for (int i = 0; i < RNN_SIMT_BWD_RPI; ++i) {
    const int b = b0 + i * (int)get_local_size(1);
    if (i >= R || b >= B) continue;
    const int bj = b * H + j;
    float dh = d.dH ? d.dH[d.dh_off + b * d.ld_dh + j] : 0.0f;
    if (d.dh_extra) dh += d.dh_extra[bj];
    if (d.has_next) dh += d.mask_h ? rec[i][0] * d.mask_h[bj] : rec[i][0];
    __global const float* g = d.Gact + d.g_off + b * G4 + j;
    const float i_g = g[0], f_g = g[H], g_g = g[2 * H], o_g = g[3 * H];
    const float tc = rnn_tanh(d.cs[d.c_off + bj]);
    const float dc = d.dc_carry[bj] + dh * o_g * (1.0f - tc * tc);
    d.dc_carry[bj] = dc * f_g;
    __global float* dg = d.dG + d.g_off + b * G4 + j;
    dg[0] = dc * g_g * i_g * (1.0f - i_g);
    dg[H] = dc * d.cs[d.c_prev_off + bj] * f_g * (1.0f - f_g);
    dg[2 * H] = dc * i_g * (1.0f - g_g * g_g);
    dg[3 * H] = dh * tc * o_g * (1.0f - o_g);
  }
}

// The direction's set by a branch, as lstm_forward_step_simt.
__kernel void lstm_backward_step_simt(LSTM_BACKWARD_DIR(Whh, 0), LSTM_BACKWARD_DIR(Whh, 1), const int B,
                                      const int H) {
  LSTM_SIMT_SLICES(RNN_SIMT_BWD_RPI, 1);
  if (get_global_id(2) == 0) {
    const LstmBackwardDir d0 = {Whh0, dG0, next_off0, has_next0, g_off0, Gact0, cs0, c_prev_off0, c_off0,
                                dH0, dh_off0, ld_dh0, dh_extra0, dhrec0, mask_h0, dc_carry0};
    lstm_backward_simt(d0, B, H, As, Ws);
  } else {
    const LstmBackwardDir d1 = {Whh1, dG1, next_off1, has_next1, g_off1, Gact1, cs1, c_prev_off1, c_off1,
                                dH1, dh_off1, ld_dh1, dh_extra1, dhrec1, mask_h1, dc_carry1};
    lstm_backward_simt(d1, B, H, As, Ws);
  }
}
#undef LSTM_SIMT_SLICES
#undef LSTM_FORWARD_DIR
#undef LSTM_BACKWARD_DIR
