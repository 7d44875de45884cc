// oneDNN's RNN primitives as the CPU peer of the recurrent benchmarks: lstm_forward /
// lstm_backward (unidirectional and bidirectional_concat) and lbr_gru_forward /
// lbr_gru_backward (the linear-before-reset GRU, PyTorch's form), f32, on the same shapes.
// Built when CMake finds oneDNN (Debian libdnnl-dev); otherwise onednn_available() is false.
#pragma once

namespace gesturecl::bench {

enum class RnnKind { Lstm, BiLstm, Gru };

bool onednn_available();

// Best wall seconds over `repeats` calls (after a warm-up) of forward (train = false:
// forward_inference) or forward_training + backward (train = true), x (T, B, I), hidden H.
// Weights are reordered into the primitive's layouts once, outside the timing; throws when the
// output was not computed (left at its fill value). 0 when oneDNN is not available.
double onednn_rnn_seconds(RnnKind kind, bool train, int T, int B, int I, int H, int repeats);

// Best wall seconds of oneDNN's f32 matmul C(M,N) = op(A) op(B) in the same layout as our GEMM
// form (row-major; TN reads A stored (K, M), NT reads B stored (N, K)), after a warm-up; 0
// when oneDNN is not available. `form`: 0 NN, 1 TN, 2 NT (nn::GemmForm's order).
double onednn_matmul_seconds(int form, int M, int N, int K, int repeats);

}  // namespace gesturecl::bench
