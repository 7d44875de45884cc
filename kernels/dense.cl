// dense.cl: the activations of the Dense layer (its product is a GEMM, gemm.cl), in place on
// the layer output, and their backward from the output value (relu' = y > 0,
// sigmoid' = y (1 - y), tanh' = 1 - y^2).
// kind: 0 linear, 1 relu, 2 sigmoid, 3 tanh.

__kernel void activation_forward(__global float* y, const int n, const int kind) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float v = y[i];
  if (kind == 1) y[i] = v < 0.0f ? 0.0f : v;  // not fmax, which turns a NaN into 0: NaN stays NaN, as in PyTorch
  else if (kind == 2) y[i] = 1.0f / (1.0f + exp(-v));
  else if (kind == 3) y[i] = tanh(v);
}

// dpre = dy * f'(pre), computed from y = f(pre).
__kernel void activation_backward(__global float* dpre, __global const float* dy,
                                  __global const float* y, const int n, const int kind) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float g = dy[i], v = y[i];
  float d = g;
  if (kind == 1) d = v > 0.0f ? g : 0.0f;
  else if (kind == 2) d = g * v * (1.0f - v);
  else if (kind == 3) d = g * (1.0f - v * v);
  dpre[i] = d;
}
