// oneDNN's RNN primitives as the CPU peer of the recurrent benchmarks: lstm_forward /
// lstm_backward (unidirectional and bidirectional_concat) and lbr_gru_forward /
// lbr_gru_backward (the linear-before-reset GRU, PyTorch's form), f32, on the same shapes.
// Built when CMake finds oneDNN (Debian libdnnl-dev); otherwise onednn_available() is false.
#pragma once

#include "bench/bench_util.hpp"

namespace gesturecl::bench {

enum class RnnKind { Lstm, BiLstm, Gru };

bool onednn_available();

// The timer of one call (wall seconds; bench_util.hpp's PeerCall) of forward (train = false:
// forward_inference) or forward_training + backward (train = true), x (T, B, I), hidden H.
// The primitives are made, their weights reordered into their layouts and one warm-up call
// run when the timer is made, outside the timing; throws when that call left the output at
// its fill value (computed nothing). Empty when oneDNN is not available.
PeerCall onednn_rnn_peer(RnnKind kind, bool train, int T, int B, int I, int H);

// The timer of one call of oneDNN's f32 matmul C(M,N) = op(A) op(B) in the same layout as our
// GEMM form (row-major; TN reads A stored (K, M), NT reads B stored (N, K)), made and warmed up
// as above; empty when oneDNN is not available. `form`: 0 NN, 1 TN, 2 NT (nn::GemmForm's order).
PeerCall onednn_matmul_peer(int form, int M, int N, int K);

}  // namespace gesturecl::bench
