#include "conformance/conformance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "backend/profiling.hpp"
#include "conformance/compare.hpp"
#include "conformance/random.hpp"
#include "conformance/reference/batchnorm.hpp"
#include "conformance/reference/bilstm.hpp"
#include "conformance/reference/dense.hpp"
#include "conformance/reference/gemm.hpp"
#include "conformance/reference/gru.hpp"
#include "conformance/reference/loss.hpp"
#include "conformance/reference/lstm.hpp"
#include "conformance/reference/minibatch.hpp"
#include "conformance/reference/optim.hpp"
#include "conformance/reference/sequence.hpp"
#include "conformance/reference/softmax.hpp"
#include "conformance/rnn_util.hpp"
#include "nn/layers/batchnorm.hpp"
#include "nn/layers/dense.hpp"
#include "nn/ops/gemm.hpp"
#include "nn/layers/gru.hpp"
#include "nn/layers/loss.hpp"
#include "nn/layers/lstm.hpp"
#include "nn/layers/minibatch.hpp"
#include "nn/optim/optim.hpp"
#include "nn/ops/reduce.hpp"
#include "nn/ops/sequence_ops.hpp"
#include "nn/layers/softmax.hpp"

namespace gesturecl::conformance {

namespace {

using reference::RnnShape;

// One family's checks on one device: times the device work, compares tensors, keeps the worst.
class Runner {
 public:
  Runner(Context& ctx, bool quick, FamilyResult& result) : ctx(ctx), quick(quick), r_(result) {}
  Context& ctx;
  const bool quick;

  // Runs the layer calls of a check, adding their device time to the family's.
  void time(const std::function<void()>& work) { r_.seconds += measure_seconds(ctx, work); }

  void check(const std::string& shape, const std::string& tensor, const std::vector<float>& got,
             const std::vector<double>& want, Tolerance tol) {
    const Comparison c = compare(got, want, tol);
    ++r_.checks;
    if (c.worst_ratio > r_.worst_ratio || r_.worst_at.empty()) {
      r_.worst_ratio = std::max(r_.worst_ratio, c.worst_ratio);
      r_.worst_at = shape + " " + tensor;
    }
    if (c.ok()) return;
    ++r_.failed;
    r_.pass = false;
    if (!r_.first_failure.empty()) return;
    std::ostringstream out;
    out << shape << " " << tensor;
    if (c.size_mismatch) {
      out << ": " << c.got_size << " values, expected " << c.want_size;
    } else {
      out << "[" << c.first_bad << "]: got " << c.first_got << ", expected " << c.first_want << " ("
          << c.bad << " of " << c.count << " values outside " << tol.abs << " + " << tol.rel
          << "|w|, largest error " << c.worst_error << ")";
    }
    r_.first_failure = out.str();
  }
  void check(const std::string& shape, const std::string& tensor, float got, double want, Tolerance tol) {
    check(shape, tensor, std::vector<float>{got}, std::vector<double>{want}, tol);
  }

 private:
  FamilyResult& r_;
};

std::string dims(const std::vector<std::pair<const char*, int>>& named) {
  std::string s;
  for (const auto& [name, value] : named) s += (s.empty() ? "" : "_") + std::string(name) + std::to_string(value);
  return s;
}

// ---- GEMM: the three forms through run() (TN and NT as transpose + NN), and the direct TN and
// NT kernels, every matrix at an offset with a leading dimension wider than the matrix; all of
// C is compared, so a write into its padding columns fails too.
void gemm_family(Runner& r) {
  struct Shape { int M, N, K; };
  std::vector<Shape> shapes{{1, 1, 1}, {3, 7, 33}, {7, 93, 257}, {33, 257, 1100}, {93, 63, 256}};
  if (!r.quick) shapes.insert(shapes.end(), {{64, 1024, 256}, {6400, 63, 256}, {256, 1024, 512}});
  const struct { const char* name; reference::Form ref; nn::GemmForm form; bool direct; } forms[] = {
      {"nn", reference::Form::NN, nn::GemmForm::NN, false},
      {"tn", reference::Form::TN, nn::GemmForm::TN, false},
      {"nt", reference::Form::NT, nn::GemmForm::NT, false},
      {"tn_direct", reference::Form::TN, nn::GemmForm::TN, true},
      {"nt_direct", reference::Form::NT, nn::GemmForm::NT, true}};
  nn::Gemm gemm(r.ctx);
  std::uint32_t seed = 100;
  for (const Shape& s : shapes) {
    for (const auto& f : forms) {
      const int M = s.M, N = s.N, K = s.K;
      const int a_rows = f.ref == reference::Form::TN ? K : M, a_cols = f.ref == reference::Form::TN ? M : K;
      const int b_rows = f.ref == reference::Form::NT ? N : K, b_cols = f.ref == reference::Form::NT ? K : N;
      const int lda = a_cols + 3, ldb = b_cols + 1, ldc = N + 2, off = 5;
      const auto A = random_values(size_t(off) + size_t(a_rows) * lda, ++seed);
      const auto B = random_values(size_t(off) + size_t(b_rows) * ldb, ++seed);
      auto C = random_values(size_t(off) + size_t(M) * ldc, ++seed);
      const auto bias = random_values(size_t(N), ++seed);
      Buffer<float> a(r.ctx, to_float(A)), b(r.ctx, to_float(B)), c(r.ctx, to_float(C)), bias_dev(r.ctx, to_float(bias));
      const float beta = f.direct ? 1.0f : 0.5f;
      r.time([&] {
        if (f.direct) {
          gemm.run_direct(f.form, M, N, K, 0.75f, {&a, off, lda}, {&b, off, ldb}, beta, {&c, off, ldc}, &bias_dev);
        } else {
          gemm.run(f.form, M, N, K, 0.75f, {&a, off, lda}, {&b, off, ldb}, beta, {&c, off, ldc}, &bias_dev);
        }
      });
      const std::vector<double> A0(A.begin() + off, A.end()), B0(B.begin() + off, B.end());
      std::vector<double> C0(C.begin() + off, C.end());
      reference::gemm(f.ref, M, N, K, 0.75, A0, lda, B0, ldb, beta, C0, ldc, &bias);
      std::copy(C0.begin(), C0.end(), C.begin() + off);
      const Tolerance tol{8e-6 * std::sqrt(double(K)), 1e-5 * std::sqrt(double(K))};
      r.check(std::string(f.name) + " " + dims({{"M", M}, {"N", N}, {"K", K}}), "C", c.download(), C, tol);
    }
  }
}

// ---- Recurrent layers: forward (out, h_n, c_n) and backward (dx, dh0, dc0, the four weight
// gradients) against the references, with the device's own dropout masks.
struct RnnCase {
  RnnShape s;
  float p_in = 0.0f, p_rec = 0.0f;
  bool reverse = false;
};

std::vector<RnnCase> rnn_cases(bool quick) {
  std::vector<RnnCase> cases{{{3, 3, 7, 33}},           {{4, 9, 7, 32}, 0.0f, 0.0f, true},
                             {{2, 5, 257, 93}},          {{6, 7, 33, 32}, 0.3f, 0.2f},
                             {{1, 1, 1, 1}},             {{5, 2, 3, 16}, 0.0f, 0.0f, true}};
  if (!quick) cases.push_back({{100, 32, 256, 256}, 0.4f, 0.3f});
  return cases;
}

std::string rnn_name(const RnnCase& c) {
  return dims({{"T", c.s.T}, {"B", c.s.B}, {"I", c.s.I}, {"H", c.s.H}}) + (c.p_in > 0 ? "_dropout" : "") +
         (c.reverse ? "_reverse" : "");
}

void check_rnn_grads(Runner& r, const std::string& shape, const nn::Recurrent& layer, const std::string& prefix,
                     const reference::RnnGrads& g, Tolerance tol) {
  r.check(shape, prefix + "weight_ih.grad", layer.weight_ih.grad.download(), g.dw_ih, tol);
  r.check(shape, prefix + "weight_hh.grad", layer.weight_hh.grad.download(), g.dw_hh, tol);
  r.check(shape, prefix + "bias_ih.grad", layer.bias_ih.grad.download(), g.db_ih, tol);
  r.check(shape, prefix + "bias_hh.grad", layer.bias_hh.grad.download(), g.db_hh, tol);
}

std::vector<float> first(std::vector<float> v, size_t n) {
  v.resize(n);
  return v;
}

void lstm_family(Runner& r) {
  for (const RnnCase& c : rnn_cases(r.quick)) {
    const RnnShape& s = c.s;
    const std::string shape = rnn_name(c);
    const size_t TBI = size_t(s.T) * s.B * s.I, TBH = size_t(s.T) * s.B * s.H, BH = size_t(s.B) * s.H;
    const reference::RnnParams p = random_rnn_params(s, 4, 11);
    const auto x = random_values(TBI, 12), h0 = random_values(BH, 13), c0 = random_values(BH, 14);
    const auto dout = random_values(TBH, 15), dh_n = random_values(BH, 16), dc_n = random_values(BH, 17);
    nn::Lstm lstm(r.ctx, "lstm", s.I, s.H, c.reverse);
    upload_params(lstm, p);
    lstm.dropout = {c.p_in, c.p_rec};
    const bool train = c.p_in > 0 || c.p_rec > 0;
    Buffer<float> x_dev(r.ctx, to_float(x)), h0_dev(r.ctx, to_float(h0)), c0_dev(r.ctx, to_float(c0)), out(r.ctx, TBH);
    Buffer<float> dout_dev(r.ctx, to_float(dout)), dh_dev(r.ctx, to_float(dh_n)), dc_dev(r.ctx, to_float(dc_n));
    Buffer<float> dx(r.ctx, TBI), dh0(r.ctx, BH), dc0(r.ctx, BH);
    r.time([&] {
      lstm.forward(x_dev, s.T, s.B, {&out, s.H, 0}, &h0_dev, &c0_dev, train, {2024, 3, 10});
      lstm.backward({&dout_dev, s.H, 0}, &dh_dev, &dc_dev, &dx, false, &dh0, &dc0);
    });
    const reference::RnnMasks masks = device_masks(lstm, s.B);
    const auto ref = reference::lstm_forward(s, p, x, h0, c0, masks, c.reverse);
    r.check(shape, "out", out.download(), ref.out, kFloatTolerance);
    r.check(shape, "h_n", first(lstm.h_n().download(), BH), ref.h_n, kFloatTolerance);
    r.check(shape, "c_n", first(lstm.c_n().download(), BH), ref.c_n, kFloatTolerance);
    const auto g = reference::lstm_backward(s, p, x, h0, c0, masks, c.reverse, ref, dout, dh_n, dc_n);
    const Tolerance tol = grad_tolerance(s);
    r.check(shape, "dx", dx.download(), g.dx, tol);
    r.check(shape, "dh0", dh0.download(), g.dh0, tol);
    r.check(shape, "dc0", dc0.download(), g.dc0, tol);
    check_rnn_grads(r, shape, lstm, "", g, tol);
  }
}

void bilstm_family(Runner& r) {
  for (RnnCase c : rnn_cases(r.quick)) {
    if (c.reverse) continue;  // both directions run in every case
    const RnnShape& s = c.s;
    const std::string shape = rnn_name(c);
    const size_t TBI = size_t(s.T) * s.B * s.I, TB2H = size_t(s.T) * s.B * 2 * s.H, BH = size_t(s.B) * s.H;
    const reference::RnnParams pf = random_rnn_params(s, 4, 41), pr = random_rnn_params(s, 4, 51);
    const auto x = random_values(TBI, 42);
    const auto dout = random_values(TB2H, 43), dh_f = random_values(BH, 44), dh_r = random_values(BH, 45);
    nn::BiLstm bilstm(r.ctx, "bilstm", s.I, s.H);
    upload_params(bilstm.forward_direction(), pf);
    upload_params(bilstm.reverse_direction(), pr);
    bilstm.set_dropout({c.p_in, c.p_rec});
    const bool train = c.p_in > 0 || c.p_rec > 0;
    Buffer<float> x_dev(r.ctx, to_float(x)), out(r.ctx, TB2H), dout_dev(r.ctx, to_float(dout));
    Buffer<float> dh_f_dev(r.ctx, to_float(dh_f)), dh_r_dev(r.ctx, to_float(dh_r)), dx(r.ctx, TBI);
    r.time([&] {
      bilstm.forward(x_dev, s.T, s.B, out, train, {99, 1, 30});
      bilstm.backward(&dout_dev, &dh_f_dev, &dh_r_dev, &dx);
    });
    const auto mf = device_masks(bilstm.forward_direction(), s.B);
    const auto mr = device_masks(bilstm.reverse_direction(), s.B);
    const auto ref = reference::bilstm_forward(s, pf, pr, x, mf, mr);
    r.check(shape, "out", out.download(), ref.out, kFloatTolerance);
    const auto g = reference::bilstm_backward(s, pf, pr, x, mf, mr, ref, dout, dh_f, dh_r);
    const Tolerance tol = grad_tolerance(s);
    r.check(shape, "dx", dx.download(), g.dx, tol);
    check_rnn_grads(r, shape, bilstm.forward_direction(), "forward.", g.fwd, tol);
    check_rnn_grads(r, shape, bilstm.reverse_direction(), "reverse.", g.rev, tol);
  }
}

void gru_family(Runner& r) {
  for (const RnnCase& c : rnn_cases(r.quick)) {
    const RnnShape& s = c.s;
    const std::string shape = rnn_name(c);
    const size_t TBI = size_t(s.T) * s.B * s.I, TBH = size_t(s.T) * s.B * s.H, BH = size_t(s.B) * s.H;
    const reference::RnnParams p = random_rnn_params(s, 3, 31);
    const auto x = random_values(TBI, 32), h0 = random_values(BH, 33);
    const auto dout = random_values(TBH, 34), dh_n = random_values(BH, 35);
    nn::Gru gru(r.ctx, "gru", s.I, s.H, c.reverse);
    upload_params(gru, p);
    gru.dropout = {c.p_in, c.p_rec};
    const bool train = c.p_in > 0 || c.p_rec > 0;
    Buffer<float> x_dev(r.ctx, to_float(x)), h0_dev(r.ctx, to_float(h0)), out(r.ctx, TBH);
    Buffer<float> dout_dev(r.ctx, to_float(dout)), dh_dev(r.ctx, to_float(dh_n)), dx(r.ctx, TBI), dh0(r.ctx, BH);
    r.time([&] {
      gru.forward(x_dev, s.T, s.B, {&out, s.H, 0}, &h0_dev, train, {77, 5, 20});
      gru.backward({&dout_dev, s.H, 0}, &dh_dev, &dx, false, &dh0);
    });
    const reference::RnnMasks masks = device_masks(gru, s.B);
    const auto ref = reference::gru_forward(s, p, x, h0, masks, c.reverse);
    r.check(shape, "out", out.download(), ref.out, kFloatTolerance);
    r.check(shape, "h_n", first(gru.h_n().download(), BH), ref.h_n, kFloatTolerance);
    const auto g = reference::gru_backward(s, p, x, h0, masks, c.reverse, ref, dout, dh_n);
    const Tolerance tol = grad_tolerance(s);
    r.check(shape, "dx", dx.download(), g.dx, tol);
    r.check(shape, "dh0", dh0.download(), g.dh0, tol);
    check_rnn_grads(r, shape, gru, "", g, tol);
  }
}

// ---- Minibatch discrimination (eq. 2): out = [x, o(x)], dx and dW.
void minibatch_family(Runner& r) {
  // Groups: the per-frame discriminator's time steps (7 of 3 frames here, 100 of 32 at the paper's).
  std::vector<reference::MinibatchShape> shapes{{1, 1, 1, 1}, {3, 7, 3, 5}, {7, 33, 7, 3}, {3, 257, 93, 1},
                                                {21, 7, 3, 5, 7}};
  if (!r.quick) {
    shapes.push_back({32, 6300, 300, 5});        // the paper's minibatch discriminator, windows
    shapes.push_back({3200, 63, 300, 5, 100});   // ... per frame
  }
  for (const auto& s : shapes) {
    std::string shape = dims({{"N", s.N}, {"A", s.A}, {"K", s.K}, {"C", s.C}});
    if (s.groups > 1) shape += "_groups" + std::to_string(s.groups);
    const double k = 1.0 / std::sqrt(static_cast<double>(s.A));
    const auto W = random_values(size_t(s.A) * s.K * s.C, 12, -k, k), x = reference::minibatch_inputs(s, W, 11);
    const auto dout = random_values(size_t(s.N) * (s.A + s.K), 13);
    nn::MinibatchDiscrimination mbd(r.ctx, "minibatch", s.A, s.K, s.C);
    mbd.weight.value.upload(to_float(W));
    Buffer<float> x_dev(r.ctx, to_float(x)), out(r.ctx, size_t(s.N) * (s.A + s.K));
    Buffer<float> dout_dev(r.ctx, to_float(dout)), dx(r.ctx, size_t(s.N) * s.A);
    r.time([&] {
      mbd.forward(x_dev, s.N, out, s.groups);
      mbd.backward(dout_dev, &dx);
    });
    r.check(shape, "out", out.download(), reference::minibatch_forward(s, x, W), {1e-5 * s.N, 1e-4});
    const auto g = reference::minibatch_backward(s, x, W, dout);
    const Tolerance gtol{2e-5 * s.N, 2e-4};
    r.check(shape, "dx", dx.download(), g.dx, gtol);
    r.check(shape, "weight.grad", mbd.weight.grad.download(), g.dW, gtol);
  }
}

// ---- Dense: y = act(x W^T + b), dx, dW, db, for each activation.
void dense_family(Runner& r) {
  struct Shape { int N, I, O; };
  // 4500 x 3 -> 63: the bias gradient sums 4500 rows over a 15-column tail (llvmpipe's loop
  // limit broke the former per-column loop there; the generator's output layer is 6400 -> 63).
  std::vector<Shape> shapes{{1, 1, 1}, {7, 3, 33}, {33, 93, 7}, {93, 33, 257}, {257, 27, 256}, {4500, 3, 63}};
  if (!r.quick) shapes.push_back({6400, 27, 256});  // the generator's input layer, T*B rows
  const char* names[] = {"linear", "relu", "sigmoid", "tanh"};
  for (const Shape& s : shapes) {
    for (int kind = 0; kind < 4; ++kind) {
      const std::string shape = dims({{"N", s.N}, {"I", s.I}, {"O", s.O}}) + "_" + names[kind];
      const double k = 1.0 / std::sqrt(double(s.I));
      const auto x = random_values(size_t(s.N) * s.I, 11);
      const auto W = random_values(size_t(s.O) * s.I, 12, -k, k), b = random_values(s.O, 13, -k, k);
      const auto dy = random_values(size_t(s.N) * s.O, 14);
      nn::Dense dense(r.ctx, "fc", s.I, s.O, static_cast<nn::Activation>(kind));
      dense.weight.value.upload(to_float(W));
      dense.bias.value.upload(to_float(b));
      Buffer<float> x_dev(r.ctx, to_float(x)), y(r.ctx, size_t(s.N) * s.O), dy_dev(r.ctx, to_float(dy));
      Buffer<float> dx(r.ctx, size_t(s.N) * s.I);
      r.time([&] {
        dense.forward(x_dev, s.N, y);
        dense.backward(dy_dev, &dx);
      });
      const std::vector<float> y_dev = y.download();
      r.check(shape, "y", y_dev, reference::dense_forward(s.N, s.I, s.O, x, W, b, kind), kFloatTolerance);
      // The activation derivative from the device's y, as the layer takes it.
      const auto g = reference::dense_backward(s.N, s.I, s.O, x, W, to_double(y_dev), dy, kind);
      const Tolerance tol{2e-5 * std::sqrt(double(s.N)), 2e-4};
      r.check(shape, "dx", dx.download(), g.dx, tol);
      r.check(shape, "weight.grad", dense.weight.grad.download(), g.dW, tol);
      r.check(shape, "bias.grad", dense.bias.grad.download(), g.db, tol);
    }
  }
}

// ---- Batch norm, training (batch statistics, running-statistic update) and inference.
void batchnorm_family(Runner& r) {
  struct Shape { int R, F; };
  // 3200 x 7: seven tail features over 3200 rows (3 x 7 x 3200 iterations in the former
  // per-feature loop, past llvmpipe's 65,535).
  std::vector<Shape> shapes{{1, 1}, {3, 16}, {93, 7}, {257, 48}, {3200, 7}};
  if (!r.quick) shapes.push_back({6400, 256});
  const double eps = 1e-3, momentum = 0.99;
  for (const Shape& s : shapes) {
    for (const bool training : {true, false}) {
      if (training && s.R == 1) continue;  // one row has no batch variance to speak of
      const std::string shape = dims({{"R", s.R}, {"F", s.F}}) + (training ? "_training" : "_inference");
      const auto x = random_values(size_t(s.R) * s.F, 21, -2.0, 3.0);
      const auto gamma = random_values(s.F, 22, 0.5, 1.5), beta = random_values(s.F, 23);
      const auto rm = random_values(s.F, 24), rv = random_values(s.F, 25, 0.5, 2.0);
      const auto dy = random_values(x.size(), 26);
      nn::BatchNorm bn(r.ctx, "bn", s.F, static_cast<float>(momentum), static_cast<float>(eps));
      bn.weight.value.upload(to_float(gamma));
      bn.bias.value.upload(to_float(beta));
      bn.running_mean.upload(to_float(rm));
      bn.running_var.upload(to_float(rv));
      Buffer<float> x_dev(r.ctx, to_float(x)), y(r.ctx, x.size()), dy_dev(r.ctx, to_float(dy)), dx(r.ctx, x.size());
      r.time([&] {
        bn.forward(x_dev, s.R, y, training);
        bn.backward(dy_dev, &dx);
      });
      const reference::BatchNormStats stats =
          training ? reference::batch_stats(s.R, s.F, x) : reference::BatchNormStats{rm, rv};
      r.check(shape, "y", y.download(), reference::batchnorm_forward(s.R, s.F, x, gamma, beta, stats, eps), {1e-4, 1e-4});
      std::vector<double> want_rm = rm, want_rv = rv;
      if (training) {
        for (int f = 0; f < s.F; ++f) {
          want_rm[f] = momentum * rm[f] + (1 - momentum) * stats.mean[f];
          want_rv[f] = momentum * rv[f] + (1 - momentum) * stats.var[f];
        }
      }
      r.check(shape, "running_mean", bn.running_mean.download(), want_rm, kFloatTolerance);
      r.check(shape, "running_var", bn.running_var.download(), want_rv, kFloatTolerance);
      const auto g = reference::batchnorm_backward(s.R, s.F, x, gamma, stats, eps, dy, training);
      const Tolerance tol{3e-5 * std::sqrt(double(s.R)), 2e-4};
      r.check(shape, "dx", dx.download(), g.dx, tol);
      r.check(shape, "weight.grad", bn.weight.grad.download(), g.dgamma, tol);
      r.check(shape, "bias.grad", bn.bias.grad.download(), g.dbeta, tol);
    }
  }
}

// ---- Softmax over rows, forward and backward, with logits large enough to need the max shift.
void softmax_family(Runner& r) {
  std::vector<std::pair<int, int>> shapes{{1, 1}, {93, 7}, {257, 5}, {3, 257}};
  if (!r.quick) shapes.push_back({6400, 5});
  for (const auto& [rows, C] : shapes) {
    const std::string shape = dims({{"rows", rows}, {"C", C}});
    const auto x = random_values(size_t(rows) * C, 3, -40, 40), dy = random_values(size_t(rows) * C, 4);
    Buffer<float> x_dev(r.ctx, to_float(x)), y(r.ctx, x.size()), dy_dev(r.ctx, to_float(dy)), dx(r.ctx, x.size());
    nn::Softmax softmax(r.ctx);
    r.time([&] {
      softmax.forward(x_dev, rows, C, y);
      softmax.backward(dy_dev, dx);
    });
    const auto want_y = reference::softmax_forward(rows, C, x);
    r.check(shape, "y", y.download(), want_y, kFloatTolerance);
    r.check(shape, "dx", dx.download(), reference::softmax_backward(rows, C, want_y, dy), kFloatTolerance);
  }
}

// ---- Losses: the value (a mean, on the device) and the gradient of each.
void losses_family(Runner& r) {
  nn::Loss loss(r.ctx);
  Buffer<float> value(r.ctx, 5);
  const auto value_tol = [](double) { return Tolerance{1e-6, 1e-5}; };  // a mean of n terms
  const int scale = r.quick ? 1 : 25;
  {
    const int n = 257 * scale;
    const auto z = random_values(n, 11, -8, 8), t = random_values(n, 12, 0, 1);
    Buffer<float> z_dev(r.ctx, to_float(z)), t_dev(r.ctx, to_float(t)), grad(r.ctx, n);
    r.time([&] { loss.bce_logits(value, 0, grad, z_dev, n, 0.0f, &t_dev); });
    const auto want = reference::bce_logits(z, t);
    const std::string shape = "bce n" + std::to_string(n);
    r.check(shape, "value", value.download()[0], want.value, value_tol(want.value));
    r.check(shape, "grad", grad.download(), want.grad, kFloatTolerance);
  }
  {
    const int n = 6300 * scale;
    const auto p = random_values(n, 21), t = random_values(n, 22);
    Buffer<float> p_dev(r.ctx, to_float(p)), t_dev(r.ctx, to_float(t)), grad(r.ctx, n);
    r.time([&] { loss.mse(value, 1, grad, p_dev, t_dev, n); });
    const auto want = reference::mse(p, t);
    const std::string shape = "mse n" + std::to_string(n);
    r.check(shape, "value", value.download()[1], want.value, value_tol(want.value));
    r.check(shape, "grad", grad.download(), want.grad, kFloatTolerance);
  }
  {
    const int rows = 100 * scale, C = 6;
    const auto z = random_values(size_t(rows) * C, 31, -3, 3);
    std::vector<int> labels(rows);
    for (int i = 0; i < rows; ++i) labels[i] = (i % 7 == 0) ? -1 : (i * 5) % C;
    const std::vector<double> cw{1.0, 0.5, 2.0, 1.0, 3.0, 0.25};
    Buffer<float> z_dev(r.ctx, to_float(z)), grad(r.ctx, z.size()), cw_dev(r.ctx, to_float(cw));
    Buffer<int> labels_dev(r.ctx, labels);
    r.time([&] { loss.softmax_xent(value, 2, grad, z_dev, labels_dev, rows, C, &cw_dev); });
    const auto want = reference::softmax_xent(rows, C, z, labels, cw);
    const std::string shape = "softmax_xent " + dims({{"rows", rows}, {"C", C}});
    r.check(shape, "value", value.download()[2], want.value, value_tol(want.value));
    r.check(shape, "grad", grad.download(), want.grad, kFloatTolerance);
  }
  {
    const int T = r.quick ? 7 : 100, B = r.quick ? 3 : 32, F = 63;
    const auto x = random_values(size_t(T) * B * F, 41);
    Buffer<float> x_dev(r.ctx, to_float(x)), grad(r.ctx, x.size());
    r.time([&] { loss.continuity(value, 3, grad, x_dev, T, B, F); });
    const auto want = reference::continuity(T, B, F, x);
    const std::string shape = "continuity " + dims({{"T", T}, {"B", B}, {"F", F}});
    r.check(shape, "value", value.download()[3], want.value, value_tol(want.value));
    r.check(shape, "grad", grad.download(), want.grad, kFloatTolerance);
  }
  {
    const int R = 300 * scale, J3 = 63;
    const std::vector<std::pair<int, int>> pairs{{9, 8},   {10, 8},  {11, 8},  {12, 8}, {13, 8},
                                                 {15, 16}, {17, 16}, {18, 16}, {19, 16}, {20, 16}};
    std::vector<int> flat;
    for (const auto& [tip, wrist] : pairs) {
      flat.push_back(tip);
      flat.push_back(wrist);
    }
    const auto x = random_values(size_t(R) * J3, 51), y = random_values(size_t(R) * J3, 52);
    Buffer<float> x_dev(r.ctx, to_float(x)), y_dev(r.ctx, to_float(y)), grad(r.ctx, x.size());
    Buffer<int> pairs_dev(r.ctx, flat);
    r.time([&] { loss.finger(value, 4, grad, x_dev, y_dev, R, J3, pairs_dev, static_cast<int>(pairs.size())); });
    const auto want = reference::finger(R, J3, x, y, pairs);
    const std::string shape = "finger " + dims({{"R", R}, {"J3", J3}});
    r.check(shape, "value", value.download()[4], want.value, value_tol(want.value));
    r.check(shape, "grad", grad.download(), want.grad, kFloatTolerance);
  }
}

// ---- Sequence helpers: data movement, so the tolerance is exact.
void sequence_family(Runner& r) {
  const Tolerance exact{0.0, 0.0};
  nn::SequenceOps ops(r.ctx);
  const int T = r.quick ? 7 : 100, B = r.quick ? 3 : 32, F = 63, BF = B * F;
  const std::string shape = dims({{"T", T}, {"B", B}, {"F", F}});
  const auto x = random_values(size_t(T) * BF, 61), dy = random_values(size_t(T) * BF, 62);
  Buffer<float> x_dev(r.ctx, to_float(x)), dy_dev(r.ctx, to_float(dy)), out(r.ctx, x.size()), dx(r.ctx, x.size());

  r.time([&] { ops.frame_offsets(out, x_dev, T, BF); });
  r.check(shape, "frame_offsets", out.download(), reference::frame_offsets(T, BF, x), {1e-6, 1e-6});
  r.time([&] { ops.frame_offsets_backward(dx, dy_dev, T, BF); });
  r.check(shape, "frame_offsets_backward", dx.download(), reference::frame_offsets_backward(T, BF, dy), {1e-6, 1e-6});
  r.time([&] { ops.reverse_time(out, x_dev, T, BF); });
  r.check(shape, "reverse_time", out.download(), reference::reverse_time(T, BF, x), exact);

  Buffer<float> step(r.ctx, size_t(BF));
  r.time([&] { ops.select_step(step, x_dev, T - 1, BF); });
  r.check(shape, "select_step", step.download(), reference::select_step(T - 1, BF, x), exact);
  Buffer<float> dstep(r.ctx, to_float(std::vector<double>(dy.begin(), dy.begin() + BF)));
  r.time([&] { ops.select_step_backward(dx, dstep, T - 1, T, BF); });
  r.check(shape, "select_step_backward", dx.download(),
          reference::select_step_backward(T - 1, T, BF, std::vector<double>(dy.begin(), dy.begin() + BF)), exact);

  r.time([&] { ops.swap_leading_axes(out, x_dev, T, B, F); });
  r.check(shape, "swap_leading_axes", out.download(), reference::swap_leading_axes(T, B, F, x), exact);

  // The 21 -> 16 joint subset as a column gather of 48 of 63 coordinates, and its scatter.
  const int R = T * B, F_out = 48;
  std::vector<int> index(F_out);
  for (int i = 0; i < F_out; ++i) index[i] = (i * 4) % F;
  Buffer<int> index_dev(r.ctx, index);
  Buffer<float> gathered(r.ctx, size_t(R) * F_out);
  r.time([&] { ops.gather_columns(gathered, x_dev, index_dev, R, F, F_out); });
  r.check(shape, "gather_columns", gathered.download(), reference::gather_columns(R, F, index, x), exact);
  const auto dg = random_values(size_t(R) * F_out, 63);
  Buffer<float> dg_dev(r.ctx, to_float(dg));
  r.time([&] { ops.scatter_columns(dx, dg_dev, index_dev, R, F, F_out); });
  r.check(shape, "scatter_columns", dx.download(), reference::scatter_columns(R, F, index, dg), {1e-6, 1e-6});

  const auto scale = random_values(size_t(F), 64);
  Buffer<float> scale_dev(r.ctx, to_float(scale));
  r.time([&] { ops.scale_columns(out, x_dev, scale_dev, R, F); });
  r.check(shape, "scale_columns", out.download(), reference::scale_columns(R, F, scale, x), kFloatTolerance);

  // concat of (R, F) and (R, 7) along features, and its backward.
  const int Fb = 7;
  const auto b = random_values(size_t(R) * Fb, 65);
  Buffer<float> b_dev(r.ctx, to_float(b)), cat(r.ctx, size_t(R) * (F + Fb));
  r.time([&] { ops.concat(cat, x_dev, F, b_dev, Fb, R); });
  std::vector<double> want_cat;
  for (int i = 0; i < R; ++i) {
    want_cat.insert(want_cat.end(), x.begin() + size_t(i) * F, x.begin() + size_t(i + 1) * F);
    want_cat.insert(want_cat.end(), b.begin() + size_t(i) * Fb, b.begin() + size_t(i + 1) * Fb);
  }
  r.check(shape, "concat", cat.download(), want_cat, exact);
  Buffer<float> da(r.ctx, size_t(R) * F), db(r.ctx, size_t(R) * Fb), dcat(r.ctx, to_float(want_cat));
  r.time([&] { ops.concat_backward(&da, &db, dcat, F, Fb, R); });
  r.check(shape, "concat_backward a", da.download(), x, exact);
  r.check(shape, "concat_backward b", db.download(), b, exact);
}

// ---- Optimizers (three steps of RMSprop and of Adam), gradient zeroing and global-norm clipping.
void optimizers_family(Runner& r) {
  const int n = r.quick ? 257 : 100003;
  const std::string shape = "n" + std::to_string(n);
  const auto p0 = random_values(n, 1), g = random_values(n, 2);
  nn::Param rms_p(r.ctx, "p", {n}), adam_p(r.ctx, "q", {n});
  for (nn::Param* p : {&rms_p, &adam_p}) {
    p->value.upload(to_float(p0));
    p->grad.upload(to_float(g));
  }
  nn::RmsProp rms(r.ctx, {&rms_p}, 0.01f);
  nn::Adam adam(r.ctx, {&adam_p}, 0.01f);
  std::vector<double> want_rms = p0, want_adam = p0;
  reference::RmsPropState rs;
  reference::AdamState as;
  for (int step = 0; step < 3; ++step) {
    r.time([&] {
      rms.step();
      adam.step();
    });
    reference::rmsprop_step(want_rms, g, rs, 0.01, 0.9, 1e-7);
    reference::adam_step(want_adam, g, as, 0.01, 0.9, 0.999, 1e-7);
  }
  r.check(shape, "rmsprop", rms_p.value.download(), want_rms, kFloatTolerance);
  r.check(shape, "adam", adam_p.value.download(), want_adam, kFloatTolerance);

  // Global-norm clipping over two tensors, then zeroing.
  nn::Param a(r.ctx, "a", {n}), b(r.ctx, "b", {7});
  std::vector<double> ga = random_values(n, 3), gb = random_values(7, 4);
  a.grad.upload(to_float(ga));
  b.grad.upload(to_float(gb));
  nn::GradTools tools(r.ctx);
  r.time([&] { tools.clip_global_norm({&a, &b}, 1.5f); });
  reference::clip_global_norm({&ga, &gb}, 1.5);
  r.check(shape, "clip_global_norm a", a.grad.download(), ga, kFloatTolerance);
  r.check(shape, "clip_global_norm b", b.grad.download(), gb, kFloatTolerance);
  r.time([&] { tools.zero({&a, &b}); });
  r.check(shape, "zero", a.grad.download(), std::vector<double>(n, 0.0), {0.0, 0.0});
}

// ---- Reductions: sums (plain, scaled, of squares) and the discriminators' binary accuracy.
void reductions_family(Runner& r) {
  nn::Reduce reduce(r.ctx);
  std::vector<int> sizes{1, 7, 257, 6400};
  if (!r.quick) sizes.push_back(100003);
  for (const int n : sizes) {
    const std::string shape = "n" + std::to_string(n);
    const auto x = random_values(n, 1);
    Buffer<float> x_dev(r.ctx, to_float(x)), out(r.ctx, 3);
    r.time([&] {
      reduce.sum(out, 0, x_dev, n);
      reduce.sum(out, 1, x_dev, n, 0.5f, nullptr, false, /*square=*/true);
      reduce.binary_accuracy(out, 2, x_dev, n, 1.0f);
    });
    double s = 0, abs_sum = 0, sq = 0, above = 0;
    for (double v : x) {
      s += v;
      abs_sum += std::fabs(v);
      sq += v * v;
      above += v > 0 ? 1 : 0;
    }
    const std::vector<float> got = out.download();
    r.check(shape, "sum", got[0], s, {1e-6 * abs_sum + 1e-7, 0.0});
    r.check(shape, "sum of squares / 2", got[1], 0.5 * sq, {0.0, 1e-5});
    r.check(shape, "binary_accuracy", got[2], above / n, {1e-6, 0.0});
  }
}

using Family = void (*)(Runner&);
const std::vector<std::pair<std::string, Family>>& families() {
  static const std::vector<std::pair<std::string, Family>> list{
      {"gemm", gemm_family},          {"lstm", lstm_family},
      {"bilstm", bilstm_family},      {"gru", gru_family},
      {"minibatch", minibatch_family}, {"dense", dense_family},
      {"batchnorm", batchnorm_family}, {"softmax", softmax_family},
      {"losses", losses_family},      {"sequence", sequence_family},
      {"optimizers", optimizers_family}, {"reductions", reductions_family}};
  return list;
}

void run_family(Family f, Context& ctx, bool quick, FamilyResult& result) {
  Runner runner(ctx, quick, result);
  try {
    f(runner);
  } catch (const std::exception& e) {
    result.pass = false;
    ++result.failed;
    if (result.first_failure.empty()) result.first_failure = std::string("error: ") + e.what();
  }
}

}  // namespace

bool Report::pass() const {
  return !families.empty() &&
         std::all_of(families.begin(), families.end(), [](const FamilyResult& f) { return f.pass; });
}

std::vector<std::string> family_names() {
  std::vector<std::string> names;
  for (const auto& f : families()) names.push_back(f.first);
  return names;
}

Report run(Context& ctx, bool quick, Context* peer, std::ostream* progress,
           const std::vector<std::string>& only) {
  for (const std::string& name : only) {
    const auto& all = families();
    if (std::none_of(all.begin(), all.end(), [&](const auto& f) { return f.first == name; })) {
      std::string known;
      for (const auto& f : all) known += (known.empty() ? "" : ", ") + f.first;
      throw std::invalid_argument("no kernel family '" + name + "' (the families: " + known + ")");
    }
  }
  Report report;
  report.device = ctx.device().label();
  report.timed = ctx.timestamps_usable();
  report.quick = quick;
  if (peer) report.peer_device = peer->device().label();
  for (const auto& [name, f] : families()) {
    if (!only.empty() && std::find(only.begin(), only.end(), name) == only.end()) continue;
    if (progress) *progress << "conformance: " << name << " ..." << std::flush;
    FamilyResult result;
    result.family = name;
    run_family(f, ctx, quick, result);
    // The times come from a second run: the first one paid for building the programs (and,
    // on some drivers, compiling kernels at their first launch).
    FamilyResult again;
    run_family(f, ctx, quick, again);
    result.seconds = again.seconds;
    // The second run is checked too: a device that fails only once it is warm fails.
    if (!again.pass) {
      if (result.pass) result.first_failure = again.first_failure + " (in the second, timed run)";
      result.pass = false;
      result.failed += again.failed;
    }
    if (peer) {
      FamilyResult warm, on_peer;
      run_family(f, *peer, quick, warm);
      run_family(f, *peer, quick, on_peer);
      result.peer_seconds = on_peer.pass ? on_peer.seconds : -1.0;
    }
    if (progress) *progress << (result.pass ? " pass" : " FAIL") << " (" << result.checks << " checks)\n";
    report.families.push_back(std::move(result));
  }
  return report;
}

std::string format_report(const Report& report) {
  std::ostringstream out;
  out << "conformance on " << report.device << (report.quick ? " (quick)" : "") << "\n";
  if (!report.timed) out << "(this driver's profiling timestamps are unusable: times are wall time)\n";
  const bool peer = !report.peer_device.empty();
  if (peer) out << "time against " << report.peer_device << "\n";
  char line[512];
  std::snprintf(line, sizeof line, "%-11s %-5s %7s %12s %11s %11s %9s\n", "family", "", "checks",
                "worst err/tol", "ms", peer ? "peer ms" : "", peer ? "speed" : "");
  out << line;
  for (const FamilyResult& f : report.families) {
    char peer_ms[32] = "", speed[32] = "";
    if (peer && f.peer_seconds > 0) {
      std::snprintf(peer_ms, sizeof peer_ms, "%.1f", f.peer_seconds * 1e3);
      std::snprintf(speed, sizeof speed, "%.3gx", f.seconds > 0 ? f.peer_seconds / f.seconds : 0.0);
    }
    std::snprintf(line, sizeof line, "%-11s %-5s %7d %12.3g %11.1f %11s %9s\n", f.family.c_str(),
                  f.pass ? "pass" : "FAIL", f.checks, f.worst_ratio, f.seconds * 1e3, peer_ms, speed);
    out << line;
    if (!f.pass) out << "    first " << (f.first_failure.rfind("error: ", 0) == 0 ? "failure" : "mismatch") << ": " << f.first_failure << "\n";
  }
  int failed = 0;
  for (const FamilyResult& f : report.families) failed += f.pass ? 0 : 1;
  out << (report.pass() ? "all " + std::to_string(report.families.size()) + " families pass"
                        : std::to_string(failed) + " of " + std::to_string(report.families.size()) +
                              " families FAIL")
      << (peer ? "; speed = peer time / this device's time (above 1: faster than the peer)" : "") << "\n";
  return out.str();
}

std::string report_json(const Report& report) {
  nlohmann::json j;
  j["device"] = report.device;
  j["peer_device"] = report.peer_device;
  j["timing"] = report.timed ? "device" : "wall";
  j["quick"] = report.quick;
  j["pass"] = report.pass();
  j["families"] = nlohmann::json::array();
  for (const FamilyResult& f : report.families) {
    nlohmann::json e;
    e["family"] = f.family;
    e["pass"] = f.pass;
    e["checks"] = f.checks;
    e["failed"] = f.failed;
    e["worst_error_over_tolerance"] = std::isfinite(f.worst_ratio) ? nlohmann::json(f.worst_ratio) : nlohmann::json("inf");
    e["worst_at"] = f.worst_at;
    e["first_failure"] = f.first_failure;
    e["seconds"] = f.seconds;
    if (f.peer_seconds >= 0) {
      e["peer_seconds"] = f.peer_seconds;
      e["speed_vs_peer"] = f.seconds > 0 ? f.peer_seconds / f.seconds : 0.0;
    }
    j["families"].push_back(e);
  }
  return j.dump(2) + "\n";
}

}  // namespace gesturecl::conformance
