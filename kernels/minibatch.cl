// minibatch.cl: minibatch discrimination (Salimans et al. 2016; paper eq. 2), the parts after
// the projection M = x * W (a GEMM). M is (N, K*C): N samples, K kernels of C dimensions.
//   forward:  o[i,k] = sum_{j != i} exp(-sum_c |M[i,k,c] - M[j,k,c]|)
//   backward: dM[i,k,c] = -sum_{j != i} (g[i,k] + g[j,k]) exp(-d[i,j,k]) sign(M[i,k,c] - M[j,k,c])
// where g = dL/do. The self term j == i is excluded (it would add the constant exp(0) = 1).
// Sums over j run in index order: the same bits on every run. exp is rnn.cl's rnn_exp (the
// program is rnn.cl + minibatch.cl), scalar or sixteen lanes with the same operations on each
// lane, so the row kernels and the pair kernels below give the same bits (PoCL's own exp on a
// float16 differed from its scalar exp in the last bit).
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
      if (j != i) o += rnn_exp(-mbd_distance(M, i, j, k, C, KC));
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
      const float w = (gi + dout[j * ld_dout + dout_off + k]) * rnn_exp(-mbd_distance(M, i, j, k, C, KC));
      __global const float* mj = M + j * KC + k * C;
      for (int c = 0; c < C; ++c) dm[c] -= w * sign(mi[c] - mj[c]);
    }
  }
}

// ---- The same sums with each pair's distance and exp computed once, sixteen kernels a
// work-item (one process, groups of at most MBD_PAIR_MAX_GROUP rows and kernels of at most
// MBD_PAIR_MAX_DIMS dimensions: MinibatchDiscrimination::use_pairs). Work-item (q, g): kernels
// 16q .. 16q + 15 (the lanes of float16 vectors; lanes past K repeat kernel K - 1 and store
// nothing) of group g, rows g * S .. g * S + S - 1 (G groups of S, one block). The group's M
// values are gathered once into private vectors (m[row * C + c], lane l: kernel 16q + l).
// d(a,b) and d(b,a) are the same bits (|x - y| = |y - x|, the same c order), and so are exp(-d),
// g_a + g_b and the weight w; the outer loop over a adds pair (a, b > a) to row a's sum and to
// row b's, so row b receives its terms a < b in increasing a (as the outer loop reaches them) and
// then its own terms b' > b in order: every row's sum takes the same additions in the same order
// as minibatch_forward's and minibatch_backward's, lane by lane: the same bits
// (tests/minibatch_test.cpp).
// Why: the per-frame minibatch discriminator (groups of B frames, one per time step) spent most
// of an adversarial step in the row kernels above, which compute S (S - 1) distances and exps
// per group and kernel (half of them twice) one work-item per row and kernel, in scalar code.
#define MBD_PAIR_MAX_GROUP 64
#define MBD_PAIR_MAX_DIMS 8

// Lane l: p[min(k0 + l, K - 1) * stride], kernel k0 + l's value (lanes past K repeat K - 1's).
inline float16 mbd_lanes_load(__global const float* p, const int stride, const int k0, const int K) {
  float v[16];
  for (int l = 0; l < 16; ++l) v[l] = p[min(k0 + l, K - 1) * stride];
  return vload16(0, v);
}

// p[(k0 + l) * stride] = lane l of x for the lanes of kernels below K.
inline void mbd_lanes_store(__global float* p, const int stride, const int k0, const int K, const float16 x) {
  float v[16];
  vstore16(x, 0, v);
  for (int l = 0; l < 16 && k0 + l < K; ++l) p[(k0 + l) * stride] = v[l];
}

// The group's M values, m[r * C + c] = row first + r, dimension c, kernels k0 .. k0 + 15.
inline void mbd_load_group(float16* m, __global const float* M, const int first, const int S,
                           const int k0, const int K, const int C) {
  for (int r = 0; r < S; ++r)
    for (int c = 0; c < C; ++c) m[r * C + c] = mbd_lanes_load(M + (first + r) * K * C + c, C, k0, K);
}

inline float16 mbd_distance16(const float16* m, const int a, const int b, const int C) {
  float16 d = 0.0f;
  for (int c = 0; c < C; ++c) d += fabs(m[a * C + c] - m[b * C + c]);
  return d;
}

__kernel void minibatch_forward_pairs(__global float* out, const int out_off, const int ld_out,
                                      __global const float* M, const int S, const int G, const int K,
                                      const int C) {
  const int k0 = get_global_id(0) * 16;
  const int grp = get_global_id(1);
  if (k0 >= K || grp >= G) return;
  const int first = grp * S;
  float16 m[MBD_PAIR_MAX_GROUP * MBD_PAIR_MAX_DIMS];
  float16 o[MBD_PAIR_MAX_GROUP];
  mbd_load_group(m, M, first, S, k0, K, C);
  for (int r = 0; r < S; ++r) o[r] = 0.0f;
  for (int a = 0; a < S; ++a) {
    float16 oa = o[a];  // its terms b < a, added by the earlier rounds
    for (int b = a + 1; b < S; ++b) {
      const float16 e = rnn_exp16(-mbd_distance16(m, a, b, C));
      oa += e;
      o[b] += e;
    }
    o[a] = oa;
  }
  for (int r = 0; r < S; ++r) mbd_lanes_store(out + (first + r) * ld_out + out_off, 1, k0, K, o[r]);
}

// minibatch_backward's sums, pair by pair as above: w = (g_a + g_b) exp(-d(a,b)) once, then each
// row's C partial sums (private vectors, stored to dM at the end) take -w sign(m_row - m_other)
// in the other row's index order.
__kernel void minibatch_backward_pairs(__global float* dM, __global const float* M,
                                       __global const float* dout, const int dout_off,
                                       const int ld_dout, const int S, const int G, const int K,
                                       const int C) {
  const int k0 = get_global_id(0) * 16;
  const int grp = get_global_id(1);
  if (k0 >= K || grp >= G) return;
  const int first = grp * S;
  float16 m[MBD_PAIR_MAX_GROUP * MBD_PAIR_MAX_DIMS];
  float16 dm[MBD_PAIR_MAX_GROUP * MBD_PAIR_MAX_DIMS];
  float16 g[MBD_PAIR_MAX_GROUP];
  mbd_load_group(m, M, first, S, k0, K, C);
  for (int r = 0; r < S; ++r) {
    g[r] = mbd_lanes_load(dout + (first + r) * ld_dout + dout_off, 1, k0, K);
    for (int c = 0; c < C; ++c) dm[r * C + c] = 0.0f;
  }
  for (int a = 0; a < S; ++a) {
    for (int b = a + 1; b < S; ++b) {
      const float16 w = (g[a] + g[b]) * rnn_exp16(-mbd_distance16(m, a, b, C));
      for (int c = 0; c < C; ++c) {
        dm[a * C + c] -= w * sign(m[a * C + c] - m[b * C + c]);
        dm[b * C + c] -= w * sign(m[b * C + c] - m[a * C + c]);
      }
    }
  }
  for (int r = 0; r < S; ++r)
    for (int c = 0; c < C; ++c) mbd_lanes_store(dM + (first + r) * K * C + c, C, k0, K, dm[r * C + c]);
}
