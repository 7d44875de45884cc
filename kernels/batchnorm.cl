// batchnorm.cl: batch normalisation per feature over all rows (rows = B*T of a (T, B, F)
// sequence, or B of a (B, F) batch). x is (R, F), row-major. Work-item i takes the sixteen
// features 16i .. 16i+15 as one float16 per row (explicit vectors: PoCL did not vectorise the
// one-feature-per-work-item form across work-items, and a 3200 x 256 batch took 10-24 ms a
// pass); features past the last full sixteen take the same code with their loads gathered
// (BN_LOADT). Each feature loops over the rows in order either way, so the sums are
// deterministic.
//   training:  mean, var (biased) from the batch; y = gamma (x - mean) / sqrt(var + eps) + beta;
//              running = momentum * running + (1 - momentum) * batch   (Keras' convention)
//   inference: the running statistics instead.
//
// The bodies are written once over a type V (float or float16) with its load and store.
//
// BN_PER_ITEM 1 (the SIMT kernel family, Context::batchnorm_features_per_item): one feature per
// work-item instead, in work-groups of up to 64, so that neighbouring lanes read neighbouring
// features of each row: a driver that runs work-items as vector lanes (llvmpipe, GPUs) gets
// F lanes of work instead of F / 16 work-items, each looping over the rows as before.
#ifndef BN_PER_ITEM
#define BN_PER_ITEM 16
#endif
#define BN_LOAD1(p) (*(p))
#define BN_STORE1(v, p) (*(p) = (v))
#define BN_LOAD16(p) vload16(0, (p))
#define BN_STORE16(v, p) vstore16((v), 0, (p))
// The features past the last full sixteen: lanes 0 .. bn_last are features f0 .. F-1, the
// other lanes read feature F-1 again (in bounds) and are not stored. One loop over the rows
// either way: llvmpipe ends a work-item's loops after 65,535 iterations in all (see
// tests/drivers/README.md), which a loop per tail feature (up to 15 x 3R) passed at R ~1,500.
#define BN_LANE(p, i) (p)[min(i, bn_last)]
#define BN_LOADT(p)                                                                         \
  ((float16)(BN_LANE(p, 0), BN_LANE(p, 1), BN_LANE(p, 2), BN_LANE(p, 3), BN_LANE(p, 4),      \
             BN_LANE(p, 5), BN_LANE(p, 6), BN_LANE(p, 7), BN_LANE(p, 8), BN_LANE(p, 9),      \
             BN_LANE(p, 10), BN_LANE(p, 11), BN_LANE(p, 12), BN_LANE(p, 13), BN_LANE(p, 14), \
             BN_LANE(p, 15)))
#define BN_STORET(v, p)                                                                     \
  {                                                                                         \
    const float16 bn_v = (v);                                                               \
    __global float* bn_p = (p);                                                             \
    bn_p[0] = bn_v.s0;                                                                      \
    if (bn_last >= 1) bn_p[1] = bn_v.s1;                                                    \
    if (bn_last >= 2) bn_p[2] = bn_v.s2;                                                    \
    if (bn_last >= 3) bn_p[3] = bn_v.s3;                                                    \
    if (bn_last >= 4) bn_p[4] = bn_v.s4;                                                    \
    if (bn_last >= 5) bn_p[5] = bn_v.s5;                                                    \
    if (bn_last >= 6) bn_p[6] = bn_v.s6;                                                    \
    if (bn_last >= 7) bn_p[7] = bn_v.s7;                                                    \
    if (bn_last >= 8) bn_p[8] = bn_v.s8;                                                    \
    if (bn_last >= 9) bn_p[9] = bn_v.s9;                                                    \
    if (bn_last >= 10) bn_p[10] = bn_v.sa;                                                  \
    if (bn_last >= 11) bn_p[11] = bn_v.sb;                                                  \
    if (bn_last >= 12) bn_p[12] = bn_v.sc;                                                  \
    if (bn_last >= 13) bn_p[13] = bn_v.sd;                                                  \
    if (bn_last >= 14) bn_p[14] = bn_v.se;                                                  \
  }

// Training mode's second half, with `mean` and `var` (biased) of the batch in scope: y of this
// work-item's R rows, the statistics backward uses, and the running statistics.
#define BN_NORMALISE_UPDATE(V, LOAD, STORE, f)                                        \
  {                                                                                   \
    const V inv_std = rsqrt(var + eps);                                               \
    const V g = LOAD(gamma + f), b = LOAD(beta + f);                                  \
    for (int r = 0; r < R; ++r) STORE(g * (LOAD(x + r * F + f) - mean) * inv_std + b, y + r * F + f); \
    STORE(mean, mean_out + f);                                                        \
    STORE(inv_std, inv_std_out + f);                                                  \
    STORE(momentum * LOAD(running_mean + f) + (1.0f - momentum) * mean, running_mean + f); \
    STORE(momentum * LOAD(running_var + f) + (1.0f - momentum) * var, running_var + f); \
  }

#define BN_FORWARD_TRAIN(V, LOAD, STORE, f)                                           \
  {                                                                                   \
    V s = 0.0f;                                                                       \
    for (int r = 0; r < R; ++r) s += LOAD(x + r * F + f);                             \
    const V mean = s / R;                                                             \
    V ss = 0.0f;                                                                      \
    for (int r = 0; r < R; ++r) {                                                     \
      const V d = LOAD(x + r * F + f) - mean;                                         \
      ss += d * d;                                                                    \
    }                                                                                 \
    const V var = ss / R;                                                             \
    BN_NORMALISE_UPDATE(V, LOAD, STORE, f)                                            \
  }

// Training forward. Writes y, the per-feature mean and 1/sqrt(var + eps) for backward, and
// updates the running statistics.
__kernel void batchnorm_forward_train(__global float* y, __global const float* x,
                                      __global const float* gamma, __global const float* beta,
                                      __global float* mean_out, __global float* inv_std_out,
                                      __global float* running_mean, __global float* running_var,
                                      const int R, const int F, const float momentum,
                                      const float eps) {
#if BN_PER_ITEM == 1
  const int f0 = get_global_id(0);
  if (f0 >= F) return;
  BN_FORWARD_TRAIN(float, BN_LOAD1, BN_STORE1, f0)
#else
  const int f0 = get_global_id(0) * 16;
  if (f0 >= F) return;
  if (f0 + 16 <= F) {
    BN_FORWARD_TRAIN(float16, BN_LOAD16, BN_STORE16, f0)
    return;
  }
  const int bn_last = F - 1 - f0;
  BN_FORWARD_TRAIN(float16, BN_LOADT, BN_STORET, f0)
#endif
}

#define BN_FORWARD_INFER(V, LOAD, STORE, f)                                           \
  {                                                                                   \
    const V mean = LOAD(running_mean + f), inv_std = rsqrt(LOAD(running_var + f) + eps); \
    const V g = LOAD(gamma + f), b = LOAD(beta + f);                                  \
    for (int r = 0; r < R; ++r) STORE(g * (LOAD(x + r * F + f) - mean) * inv_std + b, y + r * F + f); \
    STORE(mean, mean_out + f);                                                        \
    STORE(inv_std, inv_std_out + f);                                                  \
  }

// Inference forward with the running statistics. Writes mean and 1/sqrt(var + eps) as used.
__kernel void batchnorm_forward_infer(__global float* y, __global const float* x,
                                      __global const float* gamma, __global const float* beta,
                                      __global float* mean_out, __global float* inv_std_out,
                                      __global const float* running_mean,
                                      __global const float* running_var, const int R,
                                      const int F, const float eps) {
#if BN_PER_ITEM == 1
  const int f0 = get_global_id(0);
  if (f0 >= F) return;
  BN_FORWARD_INFER(float, BN_LOAD1, BN_STORE1, f0)
#else
  const int f0 = get_global_id(0) * 16;
  if (f0 >= F) return;
  if (f0 + 16 <= F) {
    BN_FORWARD_INFER(float16, BN_LOAD16, BN_STORE16, f0)
    return;
  }
  const int bn_last = F - 1 - f0;
  BN_FORWARD_INFER(float16, BN_LOADT, BN_STORET, f0)
#endif
}

// Backward's sums over this work-item's R rows, sum dy and sum dy * xhat (declared here), added
// to gamma's and beta's gradients unless those are null (frozen parameters, nn/layers/param.hpp);
// m and is (the forward's mean and 1/std) in scope.
#define BN_GRAD_SUMS(V, LOAD, STORE, f)                                               \
  V sum_dy = 0.0f, sum_dy_xhat = 0.0f;                                                \
  for (int r = 0; r < R; ++r) {                                                       \
    const V d = LOAD(dy + r * F + f);                                                 \
    sum_dy += d;                                                                      \
    sum_dy_xhat += d * (LOAD(x + r * F + f) - m) * is;                                \
  }                                                                                   \
  if (dgamma != 0) STORE(LOAD(dgamma + f) + sum_dy_xhat, dgamma + f);                 \
  if (dbeta != 0) STORE(LOAD(dbeta + f) + sum_dy, dbeta + f);

// Training mode's dx of this work-item's R rows, for statistics over Rn rows; m, is, g,
// sum_dy and sum_dy_xhat (over those Rn rows) in scope.
#define BN_DX_TRAINING(V, LOAD, STORE, f, Rn)                                         \
  {                                                                                   \
    const V k = g * is / (Rn);                                                        \
    for (int r = 0; r < R; ++r) {                                                     \
      const V xhat = (LOAD(x + r * F + f) - m) * is;                                  \
      STORE(k * ((Rn) * LOAD(dy + r * F + f) - sum_dy - xhat * sum_dy_xhat), dx + r * F + f); \
    }                                                                                 \
  }

#define BN_BACKWARD(V, LOAD, STORE, f)                                                \
  {                                                                                   \
    const V m = LOAD(mean + f), is = LOAD(inv_std + f), g = LOAD(gamma + f);          \
    BN_GRAD_SUMS(V, LOAD, STORE, f)                                                   \
    if (dx != 0) {                                                                    \
      if (training) {                                                                 \
        BN_DX_TRAINING(V, LOAD, STORE, f, R)                                          \
      } else {                                                                        \
        for (int r = 0; r < R; ++r) STORE(g * is * LOAD(dy + r * F + f), dx + r * F + f); \
      }                                                                               \
    }                                                                                 \
  }

// Backward. dgamma += sum dy * xhat, dbeta += sum dy (each when not null). dx: in training
// mode the statistics depend on x,
//   dx = gamma * inv_std / R * (R dy - sum dy - xhat * sum(dy * xhat)),
// in inference mode they are constants: dx = gamma * inv_std * dy.
__kernel void batchnorm_backward(__global float* dx, __global const float* dy,
                                 __global const float* x, __global const float* gamma,
                                 __global const float* mean, __global const float* inv_std,
                                 __global float* dgamma, __global float* dbeta, const int R,
                                 const int F, const int training) {
#if BN_PER_ITEM == 1
  const int f0 = get_global_id(0);
  if (f0 >= F) return;
  BN_BACKWARD(float, BN_LOAD1, BN_STORE1, f0)
#else
  const int f0 = get_global_id(0) * 16;
  if (f0 >= F) return;
  if (f0 + 16 <= F) {
    BN_BACKWARD(float16, BN_LOAD16, BN_STORE16, f0)
    return;
  }
  const int bn_last = F - 1 - f0;
  BN_BACKWARD(float16, BN_LOADT, BN_STORET, f0)
#endif
}

// ---- Synchronised batch norm (data-parallel training, nn/layers/replicas.hpp) ----
// The statistics over the global batch of Rg rows, of which this replica holds R: the host sums
// each per-feature partial sum over the replicas between the launches,
//   batchnorm_sums (sum x)  -> sum over replicas -> batchnorm_sums (sum (x - mean)^2)
//   -> sum over replicas -> batchnorm_forward_apply;
//   batchnorm_backward_sums -> sum over replicas -> batchnorm_backward_apply.
// The same two-pass arithmetic as the one-process kernels above, with the row loops split at the
// replicas' boundaries; with one replica (Rg = R) they compute the same numbers.

#define BN_SUMS(V, LOAD, STORE, f)                                                    \
  {                                                                                   \
    V s = 0.0f;                                                                       \
    if (sum_x == 0) {                                                                 \
      for (int r = 0; r < R; ++r) s += LOAD(x + r * F + f);                           \
    } else {                                                                          \
      const V mean = LOAD(sum_x + f) / Rg;                                            \
      for (int r = 0; r < R; ++r) {                                                   \
        const V d = LOAD(x + r * F + f) - mean;                                       \
        s += d * d;                                                                   \
      }                                                                               \
    }                                                                                 \
    STORE(s, out + f);                                                                \
  }

// out[f] = sum_r x[r, f] when sum_x is null, else sum_r (x[r, f] - sum_x[f] / Rg)^2.
__kernel void batchnorm_sums(__global float* out, __global const float* x,
                             __global const float* sum_x, const int Rg, const int R,
                             const int F) {
#if BN_PER_ITEM == 1
  const int f0 = get_global_id(0);
  if (f0 >= F) return;
  BN_SUMS(float, BN_LOAD1, BN_STORE1, f0)
#else
  const int f0 = get_global_id(0) * 16;
  if (f0 >= F) return;
  if (f0 + 16 <= F) {
    BN_SUMS(float16, BN_LOAD16, BN_STORE16, f0)
    return;
  }
  const int bn_last = F - 1 - f0;
  BN_SUMS(float16, BN_LOADT, BN_STORET, f0)
#endif
}

#define BN_FORWARD_APPLY(V, LOAD, STORE, f)                                           \
  {                                                                                   \
    const V mean = LOAD(sum_x + f) / Rg;                                              \
    const V var = LOAD(sum_sq + f) / Rg;                                              \
    BN_NORMALISE_UPDATE(V, LOAD, STORE, f)                                            \
  }

// Training forward with the global sums: as batchnorm_forward_train.
__kernel void batchnorm_forward_apply(__global float* y, __global const float* x,
                                      __global const float* gamma, __global const float* beta,
                                      __global float* mean_out, __global float* inv_std_out,
                                      __global float* running_mean, __global float* running_var,
                                      __global const float* sum_x, __global const float* sum_sq,
                                      const int Rg, const int R, const int F,
                                      const float momentum, const float eps) {
#if BN_PER_ITEM == 1
  const int f0 = get_global_id(0);
  if (f0 >= F) return;
  BN_FORWARD_APPLY(float, BN_LOAD1, BN_STORE1, f0)
#else
  const int f0 = get_global_id(0) * 16;
  if (f0 >= F) return;
  if (f0 + 16 <= F) {
    BN_FORWARD_APPLY(float16, BN_LOAD16, BN_STORE16, f0)
    return;
  }
  const int bn_last = F - 1 - f0;
  BN_FORWARD_APPLY(float16, BN_LOADT, BN_STORET, f0)
#endif
}

#define BN_BACKWARD_SUMS(V, LOAD, STORE, f)                                           \
  {                                                                                   \
    const V m = LOAD(mean + f), is = LOAD(inv_std + f);                               \
    BN_GRAD_SUMS(V, LOAD, STORE, f)                                                   \
    STORE(sum_dy, sums + f);                                                          \
    STORE(sum_dy_xhat, sums + F + f);                                                 \
  }

// This replica's sum dy and sum dy * xhat (sums[0 .. F) and sums[F .. 2F)); gamma's and beta's
// gradients get them (the training steps average gradients over the replicas).
__kernel void batchnorm_backward_sums(__global float* sums, __global const float* dy,
                                      __global const float* x, __global const float* mean,
                                      __global const float* inv_std, __global float* dgamma,
                                      __global float* dbeta, const int R, const int F) {
#if BN_PER_ITEM == 1
  const int f0 = get_global_id(0);
  if (f0 >= F) return;
  BN_BACKWARD_SUMS(float, BN_LOAD1, BN_STORE1, f0)
#else
  const int f0 = get_global_id(0) * 16;
  if (f0 >= F) return;
  if (f0 + 16 <= F) {
    BN_BACKWARD_SUMS(float16, BN_LOAD16, BN_STORE16, f0)
    return;
  }
  const int bn_last = F - 1 - f0;
  BN_BACKWARD_SUMS(float16, BN_LOADT, BN_STORET, f0)
#endif
}

#define BN_BACKWARD_APPLY(V, LOAD, STORE, f)                                          \
  {                                                                                   \
    const V m = LOAD(mean + f), is = LOAD(inv_std + f), g = LOAD(gamma + f);          \
    const V sum_dy = LOAD(sums + f), sum_dy_xhat = LOAD(sums + F + f);                \
    BN_DX_TRAINING(V, LOAD, STORE, f, Rg)                                             \
  }

// dx of this replica's rows with the global sums: as batchnorm_backward in training mode.
__kernel void batchnorm_backward_apply(__global float* dx, __global const float* dy,
                                       __global const float* x, __global const float* gamma,
                                       __global const float* mean, __global const float* inv_std,
                                       __global const float* sums, const int Rg, const int R,
                                       const int F) {
#if BN_PER_ITEM == 1
  const int f0 = get_global_id(0);
  if (f0 >= F) return;
  BN_BACKWARD_APPLY(float, BN_LOAD1, BN_STORE1, f0)
#else
  const int f0 = get_global_id(0) * 16;
  if (f0 >= F) return;
  if (f0 + 16 <= F) {
    BN_BACKWARD_APPLY(float16, BN_LOAD16, BN_STORE16, f0)
    return;
  }
  const int bn_last = F - 1 - f0;
  BN_BACKWARD_APPLY(float16, BN_LOADT, BN_STORET, f0)
#endif
}
