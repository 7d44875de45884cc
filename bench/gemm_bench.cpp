// The GEMM kernels (kernels/gemm.cl) at the shapes the networks use, beside Eigen's GEMM
// (OpenMP, 2 threads) on the same shapes in the same run.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "bench/bench_util.hpp"
#include "bench/flops.hpp"
#include "nn/ops/gemm.hpp"

namespace gesturecl::bench {

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Eigen computing the same product in the same layout: the timer of one call (the matrices
// live as long as it does).
PeerCall eigen_peer(nn::GemmForm form, int M, int N, int K) {
  Eigen::setNbThreads(2);
  struct Operands {
    RowMatrix A, B, C;
  };
  auto m = std::make_shared<Operands>();
  m->A = RowMatrix::Constant(form == nn::GemmForm::TN ? K : M, form == nn::GemmForm::TN ? M : K, 0.5f);
  m->B = RowMatrix::Constant(form == nn::GemmForm::NT ? N : K, form == nn::GemmForm::NT ? K : N, 0.25f);
  m->C = RowMatrix(M, N);
  return wall_timer([m, form] {
    if (form == nn::GemmForm::NN) m->C.noalias() = m->A * m->B;
    else if (form == nn::GemmForm::TN) m->C.noalias() = m->A.transpose() * m->B;
    else m->C.noalias() = m->A * m->B.transpose();
  });
}

void gemm_case(benchmark::State& state, nn::GemmForm form, int M, int N, int K, bool nt_by_transpose) {
  Context& ctx = bench_context();
  const bool a_t = form == nn::GemmForm::TN, b_t = form == nn::GemmForm::NT;
  Buffer<float> A(ctx, std::vector<float>(size_t(M) * K, 0.5f));
  Buffer<float> B(ctx, std::vector<float>(size_t(K) * N, 0.25f));
  Buffer<float> C(ctx, size_t(M) * N);
  nn::Gemm gemm(ctx);
  if (nt_by_transpose) gemm.nt_path = nn::Gemm::NtPath::Transpose;
  const PeerCall peer = eigen_peer(form, M, N, K);
  run_device_case(state, gemm_flops(M, N, K), [&] {
    gemm.run(form, M, N, K, 1.0f, {&A, 0, a_t ? M : K}, {&B, 0, b_t ? K : N}, 0.0f, {&C, 0, N});
  }, peer);
}

struct Shape {
  const char* what;
  nn::GemmForm form;
  int M, N, K;
  bool in_short;
  bool nt_by_transpose = false;  // NT's former path, transpose + NN, beside gemm_nt_dot
};

}  // namespace

void register_gemm_benchmarks() {
  const Shape shapes[] = {
      {"recurrent_step", nn::GemmForm::NN, 64, 1024, 256, true},   // per-step product, B 64, H 256
      {"large", nn::GemmForm::NN, 256, 1024, 512, true},           // the large shape
      {"input_projection", nn::GemmForm::NN, 6400, 1024, 256, false},  // T*B rows
      {"weight_gradient", nn::GemmForm::TN, 1024, 256, 6400, false},   // K = T*B
      // Minibatch discrimination's forward, x (B, A) times its weight (A, K*C) at the paper's
      // sizes: NN on the weight as stored, and NT on its transpose (K*C, A).
      {"minibatch_forward", nn::GemmForm::NN, 32, 1500, 6300, false},
      {"minibatch_forward", nn::GemmForm::NT, 32, 1500, 6300, false},
      {"minibatch_dx", nn::GemmForm::NT, 32, 6300, 1500, false},
      {"minibatch_dx", nn::GemmForm::NT, 32, 6300, 1500, false, true},
      // dX of a dense layer whose weight is stored (out, in): T*B rows, K = out.
      {"dense_dx", nn::GemmForm::NT, 6400, 256, 1024, false},
      {"dense_dx", nn::GemmForm::NT, 6400, 256, 1024, false, true},
      // The generator's output layer, T*B rows to 63 coordinates: a column tail of 31 (gemm.cl's
      // gathered path).
      {"output_layer", nn::GemmForm::NN, 6400, 63, 256, true},
  };
  const char* forms[] = {"nn", "tn", "nt"};
  for (const Shape& s : shapes) {
    if (short_mode() && !s.in_short) continue;
    const std::string name = std::string("gemm_") + forms[static_cast<int>(s.form)] +
                             (s.nt_by_transpose ? "_by_transpose" : "") + "/" + s.what +
                             "/" + std::to_string(s.M) + "x" + std::to_string(s.N) + "x" + std::to_string(s.K);
    benchmark::RegisterBenchmark(name.c_str(), [s](benchmark::State& st) { gemm_case(st, s.form, s.M, s.N, s.K, s.nt_by_transpose); })
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond)
        ->MinTime(short_mode() ? 0.05 : 0.5);
  }
}

}  // namespace gesturecl::bench
