// minibatch.cl: minibatch discrimination (Salimans et al. 2016; paper eq. 2), the parts after
// the projection M = x * W (a GEMM). M is (N, K*C): N samples, K kernels of C dimensions.
//   forward:  o[i,k] = sum_{j != i} exp(-sum_c |M[i,k,c] - M[j,k,c]|)
//   backward: dM[i,k,c] = -sum_{j != i} (g[i,k] + g[j,k]) exp(-d[i,j,k]) sign(M[i,k,c] - M[j,k,c])
// where g = dL/do. The self term j == i is excluded (it would add the constant exp(0) = 1).
// Sums over j run in index order: the same bits on every run.
// M (and g) hold all N rows of the batch; a launch computes the rows row0 .. row0 + rows - 1 of
// them (out and dM hold those rows only). One process: row0 = 0, rows = N. In data-parallel
// training (nn/layers/replicas.hpp) M is every replica's rows in replica order and a replica computes
// its own rows: each sample is still compared with every other sample of the global batch.
// Groups: the rows are P blocks (one per replica; 1 in one process) of G groups of S
// consecutive rows, N = P * G * S, and a sample is compared only with the samples of its own
// group in every block (G = 1: with all of them). The per-frame minibatch discriminator
// compares the frames of one time step (rows t * B .. t * B + B - 1 of a time-major batch).

inline float mbd_distance(__global const float* M, const int i, const int j, const int k,
                          const int C, const int KC) {
  float d = 0.0f;
  for (int c = 0; c < C; ++c) d += fabs(M[i * KC + k * C + c] - M[j * KC + k * C + c]);
  return d;
}

// The first row of sample i's group in block p.
inline int mbd_group_row(const int i, const int p, const int S, const int G) {
  return (p * G + (i / S) % G) * S;
}

// Work-item (k, r): row i = row0 + r. Writes o[i,k] to out[r * ld_out + out_off + k].
__kernel void minibatch_forward(__global float* out, const int out_off, const int ld_out,
                                __global const float* M, const int S, const int G, const int P,
                                const int K, const int C, const int row0, const int rows) {
  const int k = get_global_id(0);
  const int r = get_global_id(1);
  if (k >= K || r >= rows) return;
  const int i = row0 + r;
  const int KC = K * C;
  float o = 0.0f;
  for (int p = 0; p < P; ++p) {
    const int first = mbd_group_row(i, p, S, G);
    for (int j = first; j < first + S; ++j) {
      if (j != i) o += exp(-mbd_distance(M, i, j, k, C, KC));
    }
  }
  out[r * ld_out + out_off + k] = o;
}

// Work-item (k, r): row i = row0 + r, all C columns of kernel k. g[i,k] = dout[i * ld_dout +
// dout_off + k] (all N rows). Overwrites dM's row r. Each pair (i, j) costs one distance and
// one exp for the C gradients (with a work-item per (k, c), each was computed C times: the
// backward took 7.2 ms a launch at N 32, K 300, C 5 in a training step; in alternating runs of
// minibatch_forward_backward, 9.7-12.6 -> 3.9-5.5 ms); the C partial sums stay in dM's row
// (this work-item's own C floats) and take the same additions in the same order as before.
__kernel void minibatch_backward(__global float* dM, __global const float* M,
                                 __global const float* dout, const int dout_off,
                                 const int ld_dout, const int S, const int G, const int P,
                                 const int K, const int C, const int row0, const int rows) {
  const int k = get_global_id(0);
  const int r = get_global_id(1);
  if (k >= K || r >= rows) return;
  const int KC = K * C;
  const int i = row0 + r;
  const float gi = dout[i * ld_dout + dout_off + k];
  __global const float* mi = M + i * KC + k * C;
  __global float* dm = dM + r * KC + k * C;
  for (int c = 0; c < C; ++c) dm[c] = 0.0f;
  for (int p = 0; p < P; ++p) {
    const int first = mbd_group_row(i, p, S, G);
    for (int j = first; j < first + S; ++j) {
      if (j == i) continue;
      const float w = (gi + dout[j * ld_dout + dout_off + k]) * exp(-mbd_distance(M, i, j, k, C, KC));
      __global const float* mj = M + j * KC + k * C;
      for (int c = 0; c < C; ++c) dm[c] -= w * sign(mi[c] - mj[c]);
    }
  }
}
