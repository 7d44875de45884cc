// The FLOP models of the benchmark cases, written once. A multiply-add counts 2; pointwise
// gate arithmetic is not counted (as DeepBench and oneDNN's benchdnn count RNNs).
#pragma once

namespace gesturecl::bench {

inline double gemm_flops(double M, double N, double K) { return 2.0 * M * N * K; }

// A recurrent layer of G gates: per step one (B, I+H) x (I+H, G*H) product.
inline double rnn_forward_flops(int gates, double T, double B, double I, double H) {
  return 2.0 * T * B * gates * H * (I + H);
}
// Backward: dX and dh (one product each like forward) and dW_ih, dW_hh (another): 2x forward.
inline double rnn_backward_flops(int gates, double T, double B, double I, double H) {
  return 2.0 * rnn_forward_flops(gates, T, B, I, H);
}

// Minibatch discrimination: the projection GEMM (N, A) x (A, K*C), and per pair (i, j) and
// kernel k, C differences, absolute values and sums (3 per dimension).
inline double minibatch_forward_flops(double N, double A, double K, double C) {
  return gemm_flops(N, K * C, A) + 3.0 * N * N * K * C;
}
// Backward: two GEMMs (dW, dx) and per pair the distances again plus the signed sums (5).
inline double minibatch_backward_flops(double N, double A, double K, double C) {
  return 2.0 * gemm_flops(N, K * C, A) + 5.0 * N * N * K * C;
}

}  // namespace gesturecl::bench
