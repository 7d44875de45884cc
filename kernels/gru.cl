// gru.cl: the pointwise parts of the GRU in PyTorch's form (gate order r, z, n; the reset gate
// multiplies the recurrent product: n = tanh(W_in x + b_in + r * (W_hn h + b_hn))), forward and
// backward. One recurrent GEMM per step (linear-before-reset, as cuDNN and oneDNN's lbr_gru):
//   forward, once:   XP = Xd * W_ih^T + b_ih                     (T*B rows, 3H wide)
//   forward, step t: HR_t = Hd_prev * W_hh^T + b_hh;  gru_forward_pointwise
//   backward, step t (reverse order): gru_backward_pointwise; dhrec = dHR_t * W_hh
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
  const float r = sigmoidf(x[j] + hr[j]);
  const float z = sigmoidf(x[H + j] + hr[H + j]);
  const float n = tanh(x[2 * H + j] + r * hr[2 * H + j]);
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
