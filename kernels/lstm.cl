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
  const float i_g = sigmoidf(g[j]);
  const float f_g = sigmoidf(g[H + j]);
  const float g_g = tanh(g[2 * H + j]);
  const float o_g = sigmoidf(g[3 * H + j]);
  g[j] = i_g;
  g[H + j] = f_g;
  g[2 * H + j] = g_g;
  g[3 * H + j] = o_g;
  const int bj = b * H + j;
  const float c = f_g * cs[c_prev_off + bj] + i_g * g_g;
  cs[c_off + bj] = c;
  const float h = o_g * tanh(c);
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
  const float tc = tanh(cs[c_off + bj]);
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
