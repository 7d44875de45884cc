#include "bench/onednn_peer.hpp"

#ifdef GESTURECL_HAVE_ONEDNN

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <oneapi/dnnl/dnnl.hpp>
#include <unordered_map>
#include <vector>

namespace gesturecl::bench {

namespace {

using namespace dnnl;
using tag = memory::format_tag;
using dt = memory::data_type;

// A memory of the descriptor the primitive chose, filled with a small constant (the values do
// not change the work; they keep exp and tanh away from overflow).
memory filled(const memory::desc& md, const engine& eng) {
  memory m(md, eng);
  const size_t n = md.get_size() / sizeof(float);
  auto* p = static_cast<float*>(m.get_data_handle());
  std::fill(p, p + n, 0.01f);
  return m;
}

// Weights of dims (1, D, in, G, H) in the layout the primitive chose: filled in PyTorch-like
// ldigo and reordered. Filling the chosen memory directly is wrong where it is not a plain
// layout: forward_inference picks rnn_packed for the iteration weights (a packed GEMM format
// with its own header), and there oneDNN read the constant floats as a packed matrix and left
// dst_layer untouched (it had measured 10-13 ms at T 100, B 32, I = H = 256, where the full
// LSTM takes 24 ms), so every forward-alone peer timed almost no work.
memory weights(const memory::desc& chosen, const memory::dims& dims, const engine& eng, stream& s) {
  memory user = filled({dims, dt::f32, tag::ldigo}, eng);
  if (chosen == user.get_desc()) return user;
  memory m(chosen, eng);
  reorder(user, m).execute(s, user, m);
  s.wait();
  return m;
}

// A peer that leaves its output at the fill value computed nothing (as the packed weights did):
// refuse to report its time.
void check_computed(const memory& dst, const char* what) {
  const auto* p = static_cast<const float*>(dst.get_data_handle());
  const size_t n = dst.get_desc().get_size() / sizeof(float);
  bool changed = false;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) throw std::runtime_error(std::string("oneDNN peer ") + what + ": non-finite output");
    changed = changed || p[i] != 0.01f;
  }
  if (!changed) throw std::runtime_error(std::string("oneDNN peer ") + what + ": the output was not computed");
}

// A timer of one call of `run` (which waits for its own completion), holding what the call
// needs; the warm-up has run already (it is also the check that the peer computed).
template <typename State>
PeerCall timer(std::shared_ptr<State> state) {
  return [state] { return wall_seconds([&] { state->run(); }); };
}

struct RnnPeer {
  engine eng{engine::kind::cpu, 0};
  stream s{eng};
  bool train = false;
  std::unordered_map<int, memory> fwd_args, bwd_args;
  primitive fwd, bwd;
  void run() {
    fwd.execute(s, fwd_args);
    if (train) bwd.execute(s, bwd_args);
    s.wait();
  }
};

struct MatmulPeer {
  engine eng{engine::kind::cpu, 0};
  stream s{eng};
  std::unordered_map<int, memory> args;
  primitive mm;
  void run() {
    mm.execute(s, args);
    s.wait();
  }
};

}  // namespace

bool onednn_available() { return true; }

PeerCall onednn_rnn_peer(RnnKind kind, bool train, int T, int B, int I, int H) {
  auto peer = std::make_shared<RnnPeer>();
  peer->train = train;
  engine& eng = peer->eng;
  stream& s = peer->s;
  auto& fwd_args = peer->fwd_args;
  auto& bwd_args = peer->bwd_args;
  primitive& fwd = peer->fwd;
  primitive& bwd = peer->bwd;
  const bool gru = kind == RnnKind::Gru;
  const int D = kind == RnnKind::BiLstm ? 2 : 1, G = gru ? 3 : 4, G_bias = 4;  // lbr_gru: 4 biases
  const auto dir = D == 2 ? rnn_direction::bidirectional_concat : rnn_direction::unidirectional_left2right;
  const memory::desc src_layer({T, B, I}, dt::f32, tag::tnc);
  const memory::desc iter({1, D, B, H}, dt::f32, tag::ldnc);
  const memory::dims wl_dims{1, D, I, G, H}, wi_dims{1, D, H, G, H};
  const memory::desc w_layer(wl_dims, dt::f32, tag::any);
  const memory::desc w_iter(wi_dims, dt::f32, tag::any);
  const memory::desc bias({1, D, G_bias, H}, dt::f32, tag::ldgo);
  const memory::desc dst_layer({T, B, D * H}, dt::f32, tag::tnc);
  const prop_kind fwd_kind = train ? prop_kind::forward_training : prop_kind::forward_inference;

  if (!gru) {
    lstm_forward::primitive_desc pd(
        lstm_forward::desc(fwd_kind, dir, src_layer, iter, iter, w_layer, w_iter, bias, dst_layer, iter, iter), eng);
    fwd = lstm_forward(pd);
    fwd_args = {{DNNL_ARG_SRC_LAYER, filled(pd.src_layer_desc(), eng)}, {DNNL_ARG_SRC_ITER, filled(pd.src_iter_desc(), eng)},
                {DNNL_ARG_SRC_ITER_C, filled(pd.src_iter_c_desc(), eng)}, {DNNL_ARG_WEIGHTS_LAYER, weights(pd.weights_layer_desc(), wl_dims, eng, s)},
                {DNNL_ARG_WEIGHTS_ITER, weights(pd.weights_iter_desc(), wi_dims, eng, s)}, {DNNL_ARG_BIAS, filled(pd.bias_desc(), eng)},
                {DNNL_ARG_DST_LAYER, filled(pd.dst_layer_desc(), eng)}, {DNNL_ARG_DST_ITER, filled(pd.dst_iter_desc(), eng)},
                {DNNL_ARG_DST_ITER_C, filled(pd.dst_iter_c_desc(), eng)}};
    if (train) {
      fwd_args.insert({DNNL_ARG_WORKSPACE, filled(pd.workspace_desc(), eng)});
      lstm_backward::primitive_desc bpd(
          lstm_backward::desc(prop_kind::backward, dir, src_layer, iter, iter, w_layer, w_iter, bias, dst_layer, iter, iter,
                              src_layer, iter, iter, w_layer, w_iter, bias, dst_layer, iter, iter),
          eng, pd);
      bwd = lstm_backward(bpd);
      bwd_args = fwd_args;
      bwd_args[DNNL_ARG_WEIGHTS_LAYER] = weights(bpd.weights_layer_desc(), wl_dims, eng, s);
      bwd_args[DNNL_ARG_WEIGHTS_ITER] = weights(bpd.weights_iter_desc(), wi_dims, eng, s);
      bwd_args.insert({{DNNL_ARG_DIFF_SRC_LAYER, filled(bpd.diff_src_layer_desc(), eng)},
                       {DNNL_ARG_DIFF_SRC_ITER, filled(bpd.diff_src_iter_desc(), eng)},
                       {DNNL_ARG_DIFF_SRC_ITER_C, filled(bpd.diff_src_iter_c_desc(), eng)},
                       {DNNL_ARG_DIFF_WEIGHTS_LAYER, filled(bpd.diff_weights_layer_desc(), eng)},
                       {DNNL_ARG_DIFF_WEIGHTS_ITER, filled(bpd.diff_weights_iter_desc(), eng)},
                       {DNNL_ARG_DIFF_BIAS, filled(bpd.diff_bias_desc(), eng)},
                       {DNNL_ARG_DIFF_DST_LAYER, filled(bpd.diff_dst_layer_desc(), eng)},
                       {DNNL_ARG_DIFF_DST_ITER, filled(bpd.diff_dst_iter_desc(), eng)},
                       {DNNL_ARG_DIFF_DST_ITER_C, filled(bpd.diff_dst_iter_c_desc(), eng)}});
    }
  } else {
    lbr_gru_forward::primitive_desc pd(
        lbr_gru_forward::desc(fwd_kind, dir, src_layer, iter, w_layer, w_iter, bias, dst_layer, iter), eng);
    fwd = lbr_gru_forward(pd);
    fwd_args = {{DNNL_ARG_SRC_LAYER, filled(pd.src_layer_desc(), eng)}, {DNNL_ARG_SRC_ITER, filled(pd.src_iter_desc(), eng)},
                {DNNL_ARG_WEIGHTS_LAYER, weights(pd.weights_layer_desc(), wl_dims, eng, s)}, {DNNL_ARG_WEIGHTS_ITER, weights(pd.weights_iter_desc(), wi_dims, eng, s)},
                {DNNL_ARG_BIAS, filled(pd.bias_desc(), eng)}, {DNNL_ARG_DST_LAYER, filled(pd.dst_layer_desc(), eng)},
                {DNNL_ARG_DST_ITER, filled(pd.dst_iter_desc(), eng)}};
    if (train) {
      fwd_args.insert({DNNL_ARG_WORKSPACE, filled(pd.workspace_desc(), eng)});
      lbr_gru_backward::primitive_desc bpd(
          lbr_gru_backward::desc(prop_kind::backward, dir, src_layer, iter, w_layer, w_iter, bias, dst_layer, iter,
                                 src_layer, iter, w_layer, w_iter, bias, dst_layer, iter),
          eng, pd);
      bwd = lbr_gru_backward(bpd);
      bwd_args = fwd_args;
      bwd_args[DNNL_ARG_WEIGHTS_LAYER] = weights(bpd.weights_layer_desc(), wl_dims, eng, s);
      bwd_args[DNNL_ARG_WEIGHTS_ITER] = weights(bpd.weights_iter_desc(), wi_dims, eng, s);
      bwd_args.insert({{DNNL_ARG_DIFF_SRC_LAYER, filled(bpd.diff_src_layer_desc(), eng)},
                       {DNNL_ARG_DIFF_SRC_ITER, filled(bpd.diff_src_iter_desc(), eng)},
                       {DNNL_ARG_DIFF_WEIGHTS_LAYER, filled(bpd.diff_weights_layer_desc(), eng)},
                       {DNNL_ARG_DIFF_WEIGHTS_ITER, filled(bpd.diff_weights_iter_desc(), eng)},
                       {DNNL_ARG_DIFF_BIAS, filled(bpd.diff_bias_desc(), eng)},
                       {DNNL_ARG_DIFF_DST_LAYER, filled(bpd.diff_dst_layer_desc(), eng)},
                       {DNNL_ARG_DIFF_DST_ITER, filled(bpd.diff_dst_iter_desc(), eng)}});
    }
  }
  peer->run();  // the warm-up, and the check that it computed
  check_computed(fwd_args.at(DNNL_ARG_DST_LAYER), train ? "RNN forward_training" : "RNN forward_inference");
  return timer(peer);
}

PeerCall onednn_matmul_peer(int form, int M, int N, int K) {
  auto peer = std::make_shared<MatmulPeer>();
  const engine& eng = peer->eng;
  const memory::dims a_dims{M, K}, b_dims{K, N}, c_dims{M, N};
  // A transposed operand is the same matrix stored the other way round: format tag ba.
  const memory::desc a(a_dims, dt::f32, form == 1 ? tag::ba : tag::ab);
  const memory::desc b(b_dims, dt::f32, form == 2 ? tag::ba : tag::ab);
  const memory::desc c(c_dims, dt::f32, tag::ab);
  const matmul::primitive_desc pd(matmul::desc(a, b, c), eng);
  peer->mm = matmul(pd);
  peer->args = {{DNNL_ARG_SRC, filled(pd.src_desc(), eng)},
                {DNNL_ARG_WEIGHTS, filled(pd.weights_desc(), eng)},
                {DNNL_ARG_DST, filled(pd.dst_desc(), eng)}};
  peer->run();  // the warm-up
  check_computed(peer->args.at(DNNL_ARG_DST), "matmul");
  return timer(peer);
}

}  // namespace gesturecl::bench

#else

namespace gesturecl::bench {
bool onednn_available() { return false; }
PeerCall onednn_rnn_peer(RnnKind, bool, int, int, int, int) { return nullptr; }
PeerCall onednn_matmul_peer(int, int, int, int) { return nullptr; }
}  // namespace gesturecl::bench

#endif
