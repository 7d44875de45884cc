// gemm_bench: the GEMM kernels (kernels/gemm.cl) at the shapes the networks use, timed with
// OpenCL profiling events; GFLOP/s counts a multiply-add as 2 (nn::gemm_flops).
#include <benchmark/benchmark.h>

#include <vector>

#include "backend/profiling.hpp"
#include "nn/gemm.hpp"

namespace {

using namespace gesturecl;

Context& bench_context() {
  static Context ctx(select_device_from_env());
  return ctx;
}

// args: form (0 NN, 1 TN, 2 NT), M, N, K
void BM_gemm(benchmark::State& state) {
  const auto form = static_cast<nn::GemmForm>(state.range(0));
  const int M = static_cast<int>(state.range(1)), N = static_cast<int>(state.range(2)),
            K = static_cast<int>(state.range(3));
  Context& ctx = bench_context();
  const bool a_t = form == nn::GemmForm::TN, b_t = form == nn::GemmForm::NT;
  Buffer<float> A(ctx, std::vector<float>(size_t(M) * K, 0.5f));
  Buffer<float> B(ctx, std::vector<float>(size_t(K) * N, 0.25f));
  Buffer<float> C(ctx, std::vector<float>(size_t(M) * N, 0.0f));
  nn::Gemm gemm(ctx);
  const auto run = [&] {
    return gemm.run(form, M, N, K, 1.0f, {&A, 0, a_t ? M : K}, {&B, 0, b_t ? K : N}, 0.0f, {&C, 0, N});
  };
  run().wait();  // warm-up (and program build)
  double seconds = 0.0;
  for (auto _ : state) {
    const cl::Event e = run();
    const double s = event_seconds(e, e);
    seconds += s;
    state.SetIterationTime(s);
  }
  state.counters["GFLOP/s"] = nn::gemm_flops(M, N, K) * static_cast<double>(state.iterations()) / seconds / 1e9;
}
BENCHMARK(BM_gemm)
    ->ArgNames({"form", "M", "N", "K"})
    ->Args({0, 64, 1024, 256})    // per-step recurrent product, batch 64, H 256
    ->Args({0, 256, 1024, 512})   // the large GEMM shape
    ->Args({0, 6400, 1024, 256})  // input projection of a whole batch: T*B rows
    ->Args({1, 1024, 256, 6400})  // weight gradient, K = T*B
    ->Args({2, 32, 6300, 1500})   // minibatch discrimination dx
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
